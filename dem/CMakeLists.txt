# soilsweep dem module (see docs/DESIGN.md)
