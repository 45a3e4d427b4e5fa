#include "composed.h"

namespace foresight {

template <typename T>
void ComposedBinder::bind_out(Out<T>* out) {
  dds_.bind(out);  // the DDS writer: every reader outside the process sees the output as before
  auto tee = std::make_unique<Tee<T>>();
  tee->dds = out->sink();
  out->set_sink(tee.get());
  tees_[TopicName<T>::value].push_back(std::move(tee));
}

template <typename T>
void ComposedBinder::bind_in(In<T>* in) {
  const auto it = tees_.find(TopicName<T>::value);
  if (it == tees_.end()) {
    dds_.bind(in);  // written outside the process
    return;
  }
  for (auto& t : it->second) static_cast<Tee<T>*>(t.get())->locals.push_back(in);
  ++local_inputs_;
}

#define FORESIGHT_COMPOSED_BIND_IMPL(Type, Short, Prof)                                        \
  void ComposedBinder::bind(In<foresight_msg_##Type>* in) { bind_in(in); }                     \
  void ComposedBinder::bind(Out<foresight_msg_##Type>* out) { bind_out(out); }
FORESIGHT_TOPICS(FORESIGHT_COMPOSED_BIND_IMPL)
#undef FORESIGHT_COMPOSED_BIND_IMPL

}  // namespace foresight
