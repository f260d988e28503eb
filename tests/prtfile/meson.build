# tests for src/prtfile
