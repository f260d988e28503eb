#include "test.h"
int main(void) { return prt_test_end("todo"); }
