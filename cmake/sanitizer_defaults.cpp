// Linked into every executable of a -DRELNAV_SANITIZE=ON build: the sanitizer
// runtime reads these at start-up, so tests and the CLI they spawn need no
// environment variables.
extern "C" {

const char* __asan_default_options() { return "detect_leaks=1:abort_on_error=1"; }
const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }
// The suppression statistics would otherwise follow every error message on
// stderr, and the CLI promises a one-line error.
const char* __lsan_default_options() { return "print_suppressions=0"; }

// Process-lifetime caches of third-party libraries (fontconfig and pango under
// Graphviz), not our leaks.
const char* __lsan_default_suppressions() {
  return "leak:libfontconfig\n"
         "leak:libpango\n"
         "leak:libcairo\n"
         "leak:libgvc\n"
         "leak:libcgraph\n"
         "leak:libgvplugin\n"
         "leak:libglib\n"
         "leak:libOSMesa\n"
         "leak:libgobject\n";
}

}
