# tests for src/gpu
