// Placeholder replaced by the walker demonstration; see scripts/run_main.sh.
int main() { return 0; }
