#include "base.h"
#include "mpc/ctrl.h"  // plant/ must not include mpc/
