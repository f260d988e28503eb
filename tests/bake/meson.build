# tests for src/bake
