// A perfectly good shared library that is no tipcast plugin: it exports no descriptor.
// With FIXTURE_UNRESOLVED it also needs a symbol nothing provides, so it cannot be loaded.
#define FIXTURE_EXPORT __attribute__((visibility("default")))

#ifdef FIXTURE_UNRESOLVED
extern "C" int tipcast_fixture_symbol_nobody_defines();
extern "C" FIXTURE_EXPORT int fixture_answer() { return tipcast_fixture_symbol_nobody_defines(); }
#else
extern "C" FIXTURE_EXPORT int fixture_answer() { return 42; }
#endif
