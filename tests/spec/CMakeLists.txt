# tests for spec
