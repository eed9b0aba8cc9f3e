// Test plugin: a shared library with no IRONFLIGHT_REGISTER_COMPONENT line: loading it must fail.
int ironflightEmptyPluginMarker() { return 42; }
