// The other processes of the plant driver's test (plant_driver_test.cpp): one DDS domain per
// process, so the echo component and the observer each run in a process of their own.
//   plant_driver_peer echo DOMAIN CLOCK      runs the echo component (fake_plant.h) to the run's end
//   plant_driver_peer observe DOMAIN CLOCK   joins as "observer", then prints the plant's last Health
//                                            state and failure and the PlantTruth samples it got
#include <cstdio>
#include <cstdlib>
#include <string>

#include "driver.h"
#include "fake_plant.h"
#include "runtime.h"

using namespace foresight;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: plant_driver_peer echo|observe DOMAIN lockstep|realtime\n");
    return 2;
  }
  const std::string what = argv[1];
  config::DdsConfig dds;
  dds.set_domain_id(static_cast<uint32_t>(std::atoi(argv[2])));
  config::RuntimeConfig rt = fakes::runtime(std::string(argv[3]) == "realtime" ? config::REALTIME : config::LOCKSTEP);
  if (what == "echo") {
    fakes::Echo e;
    return run_component(e, rt, dds);
  }
  Node observer("observer", rt, dds);
  dds::Reader<foresight_msg_PlantTruth> truth_r(observer.participant());
  observer.publish_health(LifeState::kReady);  // the plant waits for it: it misses nothing
  uint64_t truth = 0;
  for (int i = 0; i < 3000 && !ended(observer.state_of("plant")); ++i) {
    truth += static_cast<uint64_t>(truth_r.take_each([](const foresight_msg_PlantTruth&) {}));
    dds_sleepfor(DDS_MSECS(10));
  }
  dds_sleepfor(DDS_MSECS(100));  // samples written just before the plant's last Health
  truth += static_cast<uint64_t>(truth_r.take_each([](const foresight_msg_PlantTruth&) {}));
  std::printf("state %d\ntruth %llu\nfailure %s\n", static_cast<int>(observer.state_of("plant")),
              static_cast<unsigned long long>(truth), observer.first_failure().c_str());
  observer.publish_health(LifeState::kFinished);
  return 0;
}
