#include <cstdio>
int main() { std::puts("skullcut"); return 0; }
