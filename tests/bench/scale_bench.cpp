// placeholder: filled in by issue 11's work
int main() { return 0; }
