"""The IK's settings."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class IKOptions:
    """Solver settings; the defaults suit interactive dragging."""

    max_iterations: int = 200
    """Iteration cap."""
    position_tolerance_m: float = 1e-4
    """Converged when every targeted and supporting position error is below this, metres."""
    orientation_tolerance_rad: float = 1e-3
    """... and every orientation error below this, radians."""
    damping_min: float = 1e-6
    """Floor of the damping ``lambda`` (m^2 or rad^2)."""
    damping_error_gain: float = 0.1
    """``c`` in ``lambda = lambda_min + c |e|^2``."""
    max_step: float = 0.5
    """Largest change of any coordinate in one iteration (rad or m)."""
    posture_gain: float = 0.05
    """Fraction of the distance to the rest posture pulled back per iteration (null space)."""
    hold_gain: float = 0.3
    """Weight of the third level, which keeps untargeted hands and head in place."""
    max_secondary_step: float = 0.03
    """Largest change of any coordinate the secondary (null-space) gradient may ask for."""
    hold_untargeted: bool = True
    """Keep the feet without a target in place (position and orientation)."""
    hold_hands_and_head: bool = True
    """Also keep the hands and head without a target at their position (third priority)."""
    stall_iterations: int = 10
    """Stop when the target cost fell by less than 0.1 % over this many iterations."""
    joint_weights: tuple[tuple[str, float], ...] = (
        ("pelvis", 20.0),
        ("waist", 4.0),
        ("spine", 4.0),
        ("hip", 4.0),
        ("knee", 4.0),
        ("ankle", 4.0),
        ("neck", 2.0),
    )
    """Motion cost per DOF-name prefix or substring (default 1): the step minimizes
    ``sum(w_i v_i^2)``, so a heavier joint moves less (the arms reach before the trunk bends)."""
    max_limit_passes: int = 3
    """Re-solves per iteration that lock DOF about to cross a limit; any remaining overshoot
    is projected onto the limits."""
    polish_factor: float = 50.0
    """When every primary error is below ``polish_factor`` times its tolerance, the secondary
    gradient is switched off so the last iterations converge quadratically."""
    locked_dofs: tuple[str, ...] = ()
    """DOF held at their angle in the start posture (``q_init``): the solve moves the others
    only. A held DOF's limits are narrowed to that angle (:meth:`.limits.JointLimits.holding`),
    so it stays there exactly. Names are the model's DOF names (:func:`locked_angle_index`
    checks them)."""
    compiled_step: bool = True
    """Take each step with the compiled kernel (:mod:`.step_compiled`); False runs the pure
    numpy reference (:func:`.step.limited_step`), the same math to rounding."""
    reuse_setup: bool = True
    """Let :func:`solve_ik` reuse the calling thread's tasks and buffers from its last solve
    of the same shape (model, options, targeted effectors and their weights), only aimed
    anew: the same iterates, bit for bit, without building the problem again. False builds
    every solve afresh (the reference tests compare with)."""
