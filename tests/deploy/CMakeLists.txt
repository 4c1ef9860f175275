# tests for deploy
