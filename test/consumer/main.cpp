// A downstream program that sees naowalk only through its installed CMake package.
#include <naowalk/walking_engine.hpp>

#include <cmath>
#include <cstdio>

int main() {
  naowalk::WalkingEngine engine;
  naowalk::SensorFrame sensors;
  naowalk::MotorCommand cmd;
  for (int k = 0; k < 100; ++k) cmd = engine.step(sensors, naowalk::WalkRequest::walkOnSpot());
  for (double q : cmd.position)
    if (!std::isfinite(q)) return 1;
  std::printf("consumer: engine ran %llu cycles, horizon %d\n",
              static_cast<unsigned long long>(engine.telemetry().cycle), engine.mpcY().horizon());
  return engine.telemetry().cycle == 100 ? 0 : 1;
}
