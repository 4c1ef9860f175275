# tests for fitting
