// The sim plant behind the plant seam: the physics of plant/plant.h as a PlantInterface, with its
// truth. The plant driver (components/dds/plant_driver.h) or the in-memory loop runs it.
#pragma once

#include "config.pb.h"
#include "plant.h"
#include "plant_interface.h"

namespace foresight::plant {

// The sim plant: immutable model, mutable data, one control period per write().
class SimPlant final : public PlantInterface {
 public:
  explicit SimPlant(const config::PlantConfig& cfg);
  SimPlant(const SimPlant&) = delete;
  SimPlant& operator=(const SimPlant&) = delete;
  void reset() override;
  void read(PlantReading* r) override;
  void write(const double tau_nm[2]) override;
  bool has_truth() const override { return true; }
  bool failed() const override;
  PlantHealth health() const override;
  const PlantModel& model() const { return model_; }
  const PlantData& data() const { return data_; }

 private:
  PlantModel model_;
  PlantData data_;
};

}  // namespace foresight::plant
