extern "C" int wss_placeholder_io(void) { return 0; }
