#pragma once
#include "plant/model.h"
