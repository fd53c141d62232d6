/* The non-uniform options header on its own compiles as strict C99 and C17
 * (built twice, with -pedantic), and its defaults are those it documents. */
#include "wss_adapt_control.h"

int main(void)
{
    WssAdaptControlInput ci;
    wss_adapt_control_default_input(&ci);
    return ci.eps_switch == 0.5 && ci.pculled_vd == 0.45 && ci.scale == 1.0 && !ci.profile ? 0 : 1;
}
