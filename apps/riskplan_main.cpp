// riskplan command-line tool (placeholder until the CLI lands).
int main() { return 0; }
