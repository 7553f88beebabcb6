// Linked into every test binary that creates OpenGL contexts. Mesa's libraries keep memory
// past the end of their contexts; LeakSanitizer (the asan preset sets detect_leaks=1) would
// otherwise fail those tests for leaks that are not ours. A player run as a subprocess gets
// the same list from tests/lsan_gl.supp through LSAN_OPTIONS=suppressions=...
//
// Library names only, never our own code. Mesa's DRI driver is kept mapped by the context
// library (detail::pin_loaded_drivers), so it can be named here at all.

// LeakSanitizer calls this at start-up when it is linked in; in other builds nothing does.
extern "C" const char* __lsan_default_suppressions() {
  return "# LeakSanitizer suppressions for runs that create OpenGL contexts on Mesa (llvmpipe). They name\n"
         "# Mesa's libraries only: our code's leaks stay reported. Keep identical to the list in\n"
         "# tests/gl_test_support.cpp (gl_context_test checks).\n"
         "# OSMesa never frees its per-process manager or the buffers OSMesaMakeCurrent records (Mesa 22.3).\n"
         "leak:libOSMesa.so\n"
         "# The same Mesa code as loaded for EGL and GLX, and the LLVM it JITs with.\n"
         "leak:swrast_dri.so\n"
         "leak:libgallium\n"
         "leak:libLLVM\n";
}
