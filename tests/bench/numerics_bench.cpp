// placeholder: filled in by the numerics work (issue 9)
int main() { return 0; }
