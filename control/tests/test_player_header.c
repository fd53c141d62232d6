/* The player's public header on its own compiles as strict C99 and C17
 * (built twice, with -pedantic), and says enough to choose levels. */
#include "wss_player.h"

int main(void)
{
    const WssOption a[2] = { { 0, 1.0, 1.0, 0.0, 100.0 }, { 1, 1.0, 3.0, 5.0, 400.0 } };
    const WssOptionList l = { 2, a };
    int choice = -1;
    double q = wss_knapsack_greedy(&l, 1, 4.0, &choice);
    return choice == 1 && q == 5.0 ? 0 : 1;
}
