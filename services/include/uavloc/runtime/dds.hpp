#pragma once
// Thin RAII layer over the Cyclone DDS C API (0.10.x).
//
// Guarantees:
// - Every handle class owns exactly one dds_entity_t, is move-only, and calls dds_delete in its
//   destructor (never throws). Deleting a participant deletes its children, so a child handle
//   outliving its participant is harmless: dds_delete on a dead handle just returns an error.
// - C return codes are converted once, here: check() throws DdsError carrying dds_strretcode.
// - Typed readers/writers take the idlc-generated C struct as template parameter; the descriptor
//   is found through TopicTraits<T>, specialised once per type in topics.hpp.
// Thread-safety: Cyclone entities are thread-safe; these wrappers add no state of their own.
#include <dds/dds.h>

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace uavloc::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t rc)
      : std::runtime_error(what + ": " + dds_strretcode(rc)), rc_(rc) {}
  dds_return_t code() const { return rc_; }

 private:
  dds_return_t rc_;
};

// Throws DdsError when rc (a return code or entity handle) is negative; returns it otherwise.
inline dds_return_t check(dds_return_t rc, const char* what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

inline dds_duration_t to_dds(std::chrono::nanoseconds d) { return static_cast<dds_duration_t>(d.count()); }

// Owns one entity handle.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) : handle_(h) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& o) noexcept : handle_(std::exchange(o.handle_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      handle_ = std::exchange(o.handle_, 0);
    }
    return *this;
  }
  dds_entity_t handle() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void reset() {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Owns a dds_qos_t.
class Qos {
 public:
  Qos() : q_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos& o) : q_(dds_create_qos()) { dds_copy_qos(q_, o.q_); }
  Qos& operator=(const Qos& o) {
    if (this != &o) dds_copy_qos(q_, o.q_);
    return *this;
  }
  dds_qos_t* get() const { return q_; }

 private:
  dds_qos_t* q_;
};

class Participant : public Entity {
 public:
  // domain: DDS domain id; the network configuration comes from CYCLONEDDS_URI.
  explicit Participant(dds_domainid_t domain)
      : Entity(check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant")) {}
  // qos: the participant's USER_DATA (the identity every writer repeats, access.hpp) and, when
  // secured, the DDS Security properties.
  Participant(dds_domainid_t domain, const Qos& qos)
      : Entity(check(dds_create_participant(domain, qos.get(), nullptr), "dds_create_participant")) {}
};

// The writer QoS that carries the participant's USER_DATA (its declared identity), so a reader
// can tell who wrote a sample from the matched publication (admission.hpp). Every other policy is
// `base`'s, else the topic's, copied explicitly: exactly what a writer created without QoS gets.
inline Qos writer_qos(dds_entity_t participant, dds_entity_t topic, const Qos* base) {
  Qos q;
  if (base) q = *base;
  Qos tq;
  if (dds_get_qos(topic, tq.get()) == DDS_RETCODE_OK) dds_merge_qos(q.get(), tq.get());
  Qos pq;
  void* ud = nullptr;
  size_t n = 0;
  if (dds_get_qos(participant, pq.get()) == DDS_RETCODE_OK && dds_qget_userdata(pq.get(), &ud, &n) && ud && n > 0)
    dds_qset_userdata(q.get(), ud, n);
  dds_free(ud);
  return q;
}

template <class T>
struct TopicTraits;  // { static const dds_topic_descriptor_t* descriptor(); static const char* name(); }

template <class T>
class Topic : public Entity {
 public:
  // QoS is set on the topic; readers and writers created without QoS inherit it (Cyclone merges
  // the topic QoS into unset reader/writer policies), so profiles live in one place (qos.hpp).
  Topic(const Participant& p, const Qos& qos, const char* name = TopicTraits<T>::name())
      : Entity(check(dds_create_topic(p.handle(), TopicTraits<T>::descriptor(), name, qos.get(),
                                      nullptr),
                     "dds_create_topic")) {}
};

template <class T>
class Writer : public Entity {
 public:
  Writer(const Participant& p, const Topic<T>& t, const Qos* qos = nullptr)
      : Entity(check(dds_create_writer(p.handle(), t.handle(), writer_qos(p.handle(), t.handle(), qos).get(), nullptr),
                     "dds_create_writer")) {}

  void write(const T& sample) const { check(dds_write(handle(), &sample), "dds_write"); }
  void write(const T& sample, dds_time_t source_ts) const {
    check(dds_write_ts(handle(), &sample, source_ts), "dds_write_ts");
  }
  // Disposes the instance whose key fields are set in key_sample.
  void dispose(const T& key_sample) const { check(dds_dispose(handle(), &key_sample), "dds_dispose"); }

  uint32_t matched() const {
    dds_publication_matched_status_t st{};
    check(dds_get_publication_matched_status(handle(), &st), "dds_get_publication_matched_status");
    return st.current_count;
  }
  // Blocks until at least n readers matched or the timeout passed; returns whether they did.
  bool wait_for_readers(uint32_t n, std::chrono::nanoseconds timeout) const;
};

// A sample handed to reader callbacks: the data (valid only when info.valid_data) and its info.
template <class T>
struct Sample {
  const T& data;
  const dds_sample_info_t& info;
};

template <class T>
class Reader : public Entity {
 public:
  Reader(const Participant& p, const Topic<T>& t, const Qos* qos = nullptr)
      : Entity(check(dds_create_reader(p.handle(), t.handle(), qos ? qos->get() : nullptr, nullptr),
                     "dds_create_reader")) {}

  // Takes everything available through `from` (the reader itself or one of its conditions) using
  // loans, in batches; calls fn for each sample (including invalid-data samples that only carry an
  // instance state change). Returns the number of samples seen.
  size_t take(const std::function<void(const Sample<T>&)>& fn, dds_entity_t from = 0) const {
    return drain(fn, from ? from : handle(), true);
  }
  // Like take() but leaves samples in the reader cache (marks them read).
  size_t read(const std::function<void(const Sample<T>&)>& fn, dds_entity_t from = 0) const {
    return drain(fn, from ? from : handle(), false);
  }

  uint32_t matched() const {
    dds_subscription_matched_status_t st{};
    check(dds_get_subscription_matched_status(handle(), &st), "dds_get_subscription_matched_status");
    return st.current_count;
  }

 private:
  size_t drain(const std::function<void(const Sample<T>&)>& fn, dds_entity_t from, bool take) const {
    constexpr int kBatch = 256;
    void* samples[kBatch];
    dds_sample_info_t infos[kBatch];
    size_t total = 0;
    for (;;) {
      samples[0] = nullptr;  // request a loan
      const dds_return_t n = take ? dds_take(from, samples, infos, kBatch, kBatch)
                                  : dds_read(from, samples, infos, kBatch, kBatch);
      check(n, take ? "dds_take" : "dds_read");
      for (dds_return_t i = 0; i < n; ++i) fn(Sample<T>{*static_cast<const T*>(samples[i]), infos[i]});
      if (n > 0) check(dds_return_loan(from, samples, n), "dds_return_loan");
      total += static_cast<size_t>(n);
      if (n < kBatch) return total;
    }
  }
};

class ReadCondition : public Entity {
 public:
  explicit ReadCondition(dds_entity_t reader, uint32_t mask = DDS_ANY_STATE)
      : Entity(check(dds_create_readcondition(reader, mask), "dds_create_readcondition")) {}
};

class GuardCondition : public Entity {
 public:
  explicit GuardCondition(const Participant& p)
      : Entity(check(dds_create_guardcondition(p.handle()), "dds_create_guardcondition")) {}
  void trigger(bool on = true) const { (void)dds_set_guardcondition(handle(), on); }
  bool triggered() const {
    bool t = false;
    (void)dds_read_guardcondition(handle(), &t);
    return t;
  }
  void reset() const {
    bool t = false;
    (void)dds_take_guardcondition(handle(), &t);
  }
};

class WaitSet : public Entity {
 public:
  explicit WaitSet(const Participant& p)
      : Entity(check(dds_create_waitset(p.handle()), "dds_create_waitset")) {}
  // The attach argument comes back from wait() for every triggered entity.
  void attach(dds_entity_t e, dds_attach_t arg) const {
    check(dds_waitset_attach(handle(), e, arg), "dds_waitset_attach");
  }
  void detach(dds_entity_t e) const { (void)dds_waitset_detach(handle(), e); }
  // Returns the attach arguments of the triggered entities (empty on timeout).
  std::vector<dds_attach_t> wait(std::chrono::nanoseconds timeout) const {
    dds_attach_t xs[64];
    const dds_return_t n = check(dds_waitset_wait(handle(), xs, 64, to_dds(timeout)), "dds_waitset_wait");
    return std::vector<dds_attach_t>(xs, xs + std::min<dds_return_t>(n, 64));
  }
};

template <class T>
bool Writer<T>::wait_for_readers(uint32_t n, std::chrono::nanoseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  check(dds_set_status_mask(handle(), DDS_PUBLICATION_MATCHED_STATUS), "dds_set_status_mask");
  const dds_entity_t ws = check(dds_create_waitset(dds_get_participant(handle())), "dds_create_waitset");
  Entity ws_owner(ws);
  check(dds_waitset_attach(ws, handle(), handle()), "dds_waitset_attach");
  while (matched() < n) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    (void)dds_waitset_wait(ws, nullptr, 0, to_dds(left));
    uint32_t st = 0;
    (void)dds_take_status(handle(), &st, DDS_PUBLICATION_MATCHED_STATUS);
  }
  return true;
}

// DDS's own account of what went wrong on a participant's readers and writers (Cyclone's
// statuses, totals since each entity's creation): samples lost before they reached a reader,
// samples a reader rejected (its resource limits), and matches refused for incompatible QoS
// (requested on readers, offered on writers). The *_topic fields name a topic whose total grew
// since the previous call (empty when none did).
struct StatusTotals {
  uint64_t sample_lost = 0;
  uint64_t sample_rejected = 0;
  uint64_t incompatible_qos = 0;
  std::string sample_lost_topic, sample_rejected_topic, incompatible_qos_topic;
};
// Walks every reader and writer of `participant` (through its publishers and subscribers).
StatusTotals status_totals(dds_entity_t participant);

// Copies s into a bounded IDL string (char[N]), truncating; always NUL-terminates.
template <size_t N>
void copy_str(char (&dst)[N], std::string_view s) {
  const size_t n = std::min(s.size(), N - 1);
  s.copy(dst, n);
  dst[n] = '\0';
}

}  // namespace uavloc::dds
