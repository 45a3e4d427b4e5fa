// A source of components/ in none of its layers.
#include "base.h"
