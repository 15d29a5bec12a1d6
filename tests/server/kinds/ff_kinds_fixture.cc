#include "tests/server/kinds/ff_kinds_fixture.h"

namespace fftune::testing {

Daemon* FfApiTest::daemon_ = nullptr;
int FfApiTest::dai_ = 0, FfApiTest::feng_ = 0, FfApiTest::pkm_ = 0, FfApiTest::t1_ = 0, FfApiTest::t2_ = 0, FfApiTest::tri1_ = 0,
    FfApiTest::tri2_ = 0, FfApiTest::star_ = 0;
Json FfApiTest::pipeline_;

}  // namespace fftune::testing
