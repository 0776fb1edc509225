// Placeholder: the loop benchmark (issue 12).
int main() { return 0; }
