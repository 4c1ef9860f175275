# soilsweep db module (see docs/DESIGN.md)
