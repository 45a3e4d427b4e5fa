#include "commands.h"  // reached through an include directory: still apps/
