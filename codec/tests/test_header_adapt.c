/* The adaptation header on its own compiles as strict C99 and C17 (built
 * twice, with -pedantic), and says enough to code and count a selection. */
#include "wss_adapt.h"

int main(void)
{
    /* One split edge: Figure 11's code 1011. */
    const unsigned c = WSS_ADAPT_HOT(0) | WSS_ADAPT_HOT(1) | WSS_ADAPT_SPLIT(0);
    return wss_adapt_code4(c) == 0xb ? 0 : 1;
}
