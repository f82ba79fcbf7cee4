"""GUI panels of the designer, one module per panel."""
