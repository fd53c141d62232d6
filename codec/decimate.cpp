extern "C" int wss_placeholder_dec(void) { return 0; }
