# tests for src/render
