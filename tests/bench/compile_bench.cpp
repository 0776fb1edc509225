// Placeholder: filled in by the commit that adds the shader compile benchmark.
int main() { return 0; }
