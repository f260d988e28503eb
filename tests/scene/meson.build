# tests for src/scene
