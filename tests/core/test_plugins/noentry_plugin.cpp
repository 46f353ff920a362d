// Test library `skinning_plugin_test_noentry.so`: named like a plugin but
// without the exported entry point; the loader must refuse it.
extern "C" __attribute__((visibility("default"))) int skinning_plugin_something_else() { return 42; }
