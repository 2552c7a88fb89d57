/* Host unit tests of the firmware core (built with -fsanitize=address,undefined). */
#include "check.h"

int check_failures = 0;
int check_count = 0;

void test_control(void);
void test_chassis(void);
void test_fuzz(void);

int main(void)
{
    test_control();
    test_chassis();
    test_fuzz();
    printf("%d checks, %d failed\n", check_count, check_failures);
    return check_failures == 0 ? 0 : 1;
}
