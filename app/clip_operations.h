#pragma once
// The clip operations' use cases under the names the service includes today: the service
// (api/service/routes.cpp) moves to the headers themselves when it calls the use cases
// (issue 13), and this header goes then.

#include "app/fit_steps.h"         // IWYU pragma: export
#include "app/make_transition.h"   // IWYU pragma: export
#include "app/measure_quality.h"   // IWYU pragma: export
#include "app/setting_spelling.h"  // IWYU pragma: export
