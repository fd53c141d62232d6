/* placeholder */
typedef int wss_placeholder_t;
