# tests for diagnose
