// The one table of Foresight's topics: generated type, short name (topic "foresight/<name>"), QoS
// profile (dds::Profile). Everything that lists topics (the DDS traits, the recorder, the tools)
// expands this table, so a new topic is one line here and its CSV fields() in
// recording/topic_fields.cpp.
#pragma once

// X(Type, short_name, profile)
#define FORESIGHT_TOPICS(X)                               \
  X(JointState, "joint_state", kStream)                   \
  X(JointTorqueCommand, "joint_torque_command", kStream)  \
  X(RawWrench, "raw_wrench", kStream)                     \
  X(FilteredWrench, "filtered_wrench", kStream)           \
  X(Reference, "reference", kStream)                      \
  X(ControllerStatus, "controller_status", kStream)       \
  X(PlantTruth, "plant_truth", kStream)                   \
  X(ParameterEstimate, "parameter_estimate", kLatest)     \
  X(Health, "health", kLatest)                            \
  X(NlpSolution, "nlp_solution", kLatest)
