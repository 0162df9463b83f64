// The owner of the test executables' precompiled header (tests/CMakeLists.txt): built, never run.
int main() {
  return 0;
}
