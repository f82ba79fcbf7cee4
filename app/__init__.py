"""Workstation Designer application: scenario files, the assessment pipeline, CLI and web UI.

This package composes :mod:`human_model` and :mod:`fatigue`; only its ``web`` subpackage
imports viser.
"""
