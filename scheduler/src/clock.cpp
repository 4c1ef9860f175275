#include "soilsweep/scheduler/clock.hpp"

#include "soilsweep/db/database.hpp"

namespace soilsweep::scheduler {

double SystemClock::now_s() const { return db::now_unix_s(); }

}  // namespace soilsweep::scheduler
