"""solver: devices (gamuts), projection, perceptual metrics and the DDR iteration."""
