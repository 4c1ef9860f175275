# soilsweep fitting module (see docs/DESIGN.md)
