# soilsweep bench module (see docs/DESIGN.md)
