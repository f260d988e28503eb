# tests for src/reference
