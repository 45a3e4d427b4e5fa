// The binder of a composed process (components/dds/plant_driver.h, ComposedMember): an output is
// written to its DDS writer and, in memory, offered to every input of its topic in the process; an
// input whose topic an output of the process writes takes it from memory only, any other from DDS.
// Bind every output of the process first, then the inputs.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "component.h"
#include "driver.h"

namespace foresight {

class ComposedBinder final : public Binder {
 public:
  explicit ComposedBinder(DdsBinder& dds) : dds_(dds) {}
#define FORESIGHT_COMPOSED_BIND(Type, Short, Prof)               \
  void bind(In<foresight_msg_##Type>* in) override;              \
  void bind(Out<foresight_msg_##Type>* out) override;
  FORESIGHT_TOPICS(FORESIGHT_COMPOSED_BIND)
#undef FORESIGHT_COMPOSED_BIND
  // Inputs delivered in memory (their topic is written in the process).
  int local_inputs() const { return local_inputs_; }

 private:
  struct TeeBase {
    virtual ~TeeBase() = default;
  };
  template <typename T>
  struct Tee final : TeeBase, Sink<T> {
    Sink<T>* dds = nullptr;
    std::vector<In<T>*> locals;
    void write(const T& s) override {
      if (dds) dds->write(s);
      for (In<T>* in : locals) in->offer(s);
    }
  };
  template <typename T>
  void bind_out(Out<T>* out);
  template <typename T>
  void bind_in(In<T>* in);
  DdsBinder& dds_;
  std::map<std::string, std::vector<std::unique_ptr<TeeBase>>> tees_;  // by short topic name
  int local_inputs_ = 0;
};

}  // namespace foresight
