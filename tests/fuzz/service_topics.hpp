#pragma once
// The topics the services read, in the order the first byte of a
// fuzz_service_handlers input picks them: type, topic leaf, QoS profile.
// fuzz_make_seeds writes its seeds in the same order.
#define ARMSTACK_FUZZ_SERVICE_TOPICS(X)                               \
  X(armstack_GoalPose, kGoal, "command")                              \
  X(armstack_Program, kProgram, "command")                            \
  X(armstack_CancelRequest, kCancel, "command")                       \
  X(armstack_GripperCommand, kGripperCommand, "command")              \
  X(armstack_GripperState, kGripperState, "state")                    \
  X(armstack_CartesianTrajectory, kCartesianTrajectory, "trajectory") \
  X(armstack_JointTrajectory, kJointTrajectory, "trajectory")         \
  X(armstack_MotorCommand, kMotorCommand, "control")                  \
  X(armstack_JointState, kJointState, "state")                        \
  X(armstack_GoalStatus, kGoalStatus, "status")                       \
  X(armstack_IkRequest, kIkRequest, "request")                        \
  X(armstack_ServiceHealth, kHealth, "health")
