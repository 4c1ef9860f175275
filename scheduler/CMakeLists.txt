# soilsweep scheduler module (see docs/DESIGN.md)
