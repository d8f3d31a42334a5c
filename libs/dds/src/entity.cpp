#include "armstack/dds/entity.hpp"

namespace armstack::dds {

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.release();
  }
  return *this;
}

dds_entity_t Entity::release() noexcept {
  dds_entity_t h = handle_;
  handle_ = 0;
  return h;
}

void Entity::reset() noexcept {
  // Deleting a parent deletes its children, so a child may already be gone
  // when its owner is destroyed: ignore that (and every other) error here.
  if (handle_ > 0) (void)dds_delete(handle_);
  handle_ = 0;
}

GuardCondition::GuardCondition(const Participant& participant)
    : entity_(check(dds_create_guardcondition(participant.handle()), "create guard condition")) {}

void GuardCondition::trigger() {
  check(dds_set_guardcondition(entity_.handle(), true), "trigger guard condition");
}

void GuardCondition::clear() {
  check(dds_set_guardcondition(entity_.handle(), false), "clear guard condition");
}

WaitSet::WaitSet(const Participant& participant)
    : entity_(check(dds_create_waitset(participant.handle()), "create waitset")) {}

void WaitSet::attach(dds_entity_t entity, intptr_t tag) {
  check(dds_waitset_attach(entity_.handle(), entity, tag), "attach to waitset");
}

void WaitSet::detach(dds_entity_t entity) {
  check(dds_waitset_detach(entity_.handle(), entity), "detach from waitset");
}

std::vector<intptr_t> WaitSet::wait(std::chrono::nanoseconds timeout) {
  constexpr size_t kMaxTriggered = 16;
  dds_attach_t triggered[kMaxTriggered];
  const dds_return_t n =
      check(dds_waitset_wait(entity_.handle(), triggered, kMaxTriggered, to_dds(timeout)),
            "wait on waitset");
  return {triggered, triggered + std::min<size_t>(static_cast<size_t>(n), kMaxTriggered)};
}

}  // namespace armstack::dds
