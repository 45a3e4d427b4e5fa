#pragma once
#include "base.h"  // core/ is below framework/: allowed
#include "wire.h"  // framework/ must not include the DDS layer (dds/ is above it)
