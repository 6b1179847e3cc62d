// SPDX-License-Identifier: MIT
#pragma once
/// \file values.hpp
/// canyon::Values: the estimates of all variables, stored contiguously in one buffer of doubles.
///
/// Each variable occupies a *slot* (offset and dimension in the buffer). Keys are looked up in a
/// hash map only when variables are inserted, erased or fetched one by one; optimisers resolve every
/// factor's keys to slots once and then work on slot indices and the raw buffer, so iterations
/// touch no map. Erasing leaves a hole that is reused or squeezed out by compact(); slot indices
/// of the remaining variables never change.

#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include <canyon/core/key.hpp>
#include <canyon/util/error.hpp>

namespace canyon {

/// Where one variable lives in the buffer.
struct Slot {
  RawKey key = 0;
  std::uint32_t offset = 0;  ///< first element in Values::data()
  std::uint16_t dim = 0;
  bool alive = false;
};

class Values {
 public:
  static constexpr std::uint32_t kNoSlot = 0xffffffffu;

  /// Adds a variable. Throws if the key exists already or the value is not finite.
  template <class V>
  void insert(Key<V> key, const typename V::Vector& value) {
    insert_raw(key.raw(), V::dim, value.data());
  }

  /// Replaces the value of an existing variable.
  template <class V>
  void update(Key<V> key, const typename V::Vector& value) {
    const Slot& s = slots_[checked_slot(key.raw())];
    require_finite(key.raw(), value.data(), V::dim);
    for (int i = 0; i < V::dim; ++i) data_[s.offset + i] = value[i];
  }

  /// Inserts or updates.
  template <class V>
  void insert_or_assign(Key<V> key, const typename V::Vector& value) {
    if (exists(key)) update(key, value); else insert(key, value);
  }

  template <class V>
  bool exists(Key<V> key) const { return slot_of(key.raw()) != kNoSlot; }
  bool exists(RawKey key) const { return slot_of(key) != kNoSlot; }

  /// A read-only view of the variable's value. Throws naming the key if it is absent.
  template <class V>
  Eigen::Map<const typename V::Vector> at(Key<V> key) const {
    const Slot& s = slots_[checked_slot(key.raw())];
    return Eigen::Map<const typename V::Vector>(data_.data() + s.offset);
  }
  /// A copy of the variable's value.
  template <class V>
  typename V::Vector get(Key<V> key) const { return at(key); }

  /// Removes a variable. Throws naming the key if it is absent.
  template <class V>
  void erase(Key<V> key) { erase(key.raw()); }
  void erase(RawKey key) {
    const std::uint32_t i = checked_slot(key);
    slots_[i].alive = false;
    index_.erase(key);
    free_slots_.push_back(i);
    hole_size_ += slots_[i].dim;
    alive_dim_ -= slots_[i].dim;
    --alive_count_;
    ++structure_version_;
    if (hole_size_ > 1024 && hole_size_ * 2 > data_.size()) compact();
  }

  /// The slot index of a key, or kNoSlot.
  std::uint32_t slot_of(RawKey key) const {
    const auto it = index_.find(key);
    return it == index_.end() ? kNoSlot : it->second;
  }
  /// The slot index of a key; throws naming the key if it is absent.
  std::uint32_t checked_slot(RawKey key) const {
    const std::uint32_t i = slot_of(key);
    if (i == kNoSlot) throw Error("canyon::Values: no variable " + key_to_string(key));
    return i;
  }

  /// Calls fn(Key<V>, Eigen::Map<const V::Vector>) for every variable of kind V, in slot order
  /// (insertion order while nothing is erased; an erased slot is reused by the next insertion of the
  /// same dimension). A smoother's or a callback's untyped Values is decoded this way. Allocates nothing.
  template <class V, class Fn>
  void for_each(Fn&& fn) const {
    const std::uint8_t kind = detail::kind_index<V>();
    for (const Slot& s : slots_)
      if (s.alive && raw_key_kind(s.key) == kind)
        fn(Key<V>(raw_key_id(s.key)), Eigen::Map<const typename V::Vector>(data_.data() + s.offset));
  }
  /// The keys of every variable of kind V, in the order of for_each.
  template <class V>
  std::vector<Key<V>> keys() const {
    std::vector<Key<V>> out;
    for_each<V>([&](Key<V> k, const auto&) { out.push_back(k); });
    return out;
  }
  /// Number of variables of kind V.
  template <class V>
  std::size_t count() const {
    std::size_t n = 0;
    for_each<V>([&](Key<V>, const auto&) { ++n; });
    return n;
  }

  /// All slots, including erased ones (alive == false).
  const std::vector<Slot>& slots() const noexcept { return slots_; }
  std::size_t size() const noexcept { return alive_count_; }
  bool empty() const noexcept { return alive_count_ == 0; }
  /// Sum of the dimensions of all variables.
  std::size_t dim() const noexcept { return alive_dim_; }
  /// Changes whenever a variable is inserted or erased (not when values change).
  std::uint64_t structure_version() const noexcept { return structure_version_; }

  const double* data() const noexcept { return data_.data(); }
  double* data() noexcept { return data_.data(); }
  std::size_t buffer_size() const noexcept { return data_.size(); }

  /// Squeezes out the holes left by erased variables (slot indices stay valid).
  void compact() {
    std::vector<double> packed;
    packed.reserve(alive_dim_);
    for (Slot& s : slots_) {
      if (!s.alive) continue;
      const std::uint32_t off = static_cast<std::uint32_t>(packed.size());
      packed.insert(packed.end(), data_.begin() + s.offset, data_.begin() + s.offset + s.dim);
      s.offset = off;
    }
    data_.swap(packed);
    hole_size_ = 0;
    // Free slots now refer to no storage; they get fresh storage when reused.
    for (std::uint32_t i : free_slots_) slots_[i].offset = 0, slots_[i].dim = 0;
  }

  /// Copies the numbers (not the structure) of another Values with the same layout.
  void assign_data(const Values& other) {
    data_.resize(other.data_.size());
    std::copy(other.data_.begin(), other.data_.end(), data_.begin());
  }

  /// Room for `variables` variables of `scalars` numbers in all: inserting up to that many
  /// reallocates and rehashes nothing.
  void reserve(std::size_t variables, std::size_t scalars) {
    data_.reserve(scalars);
    slots_.reserve(variables);
    index_.reserve(variables);
  }

  void insert_raw(RawKey key, int dim, const double* value) {
    if (index_.count(key)) throw Error("canyon::Values: variable " + key_to_string(key) + " was added twice");
    require_finite(key, value, dim);
    std::uint32_t i;
    // Reuse a free slot whose storage has the same size, else a new slot with new storage.
    if (!free_slots_.empty() && slots_[free_slots_.back()].dim == dim) {
      i = free_slots_.back();
      free_slots_.pop_back();
      hole_size_ -= dim;
    } else {
      i = static_cast<std::uint32_t>(slots_.size());
      if (!free_slots_.empty()) {
        // Reuse the slot index; its old storage stays a hole until compact().
        i = free_slots_.back();
        free_slots_.pop_back();
      } else {
        slots_.emplace_back();
      }
      slots_[i].offset = static_cast<std::uint32_t>(data_.size());
      slots_[i].dim = static_cast<std::uint16_t>(dim);
      data_.resize(data_.size() + dim);
    }
    slots_[i].key = key;
    slots_[i].alive = true;
    for (int j = 0; j < dim; ++j) data_[slots_[i].offset + j] = value[j];
    index_.emplace(key, i);
    alive_dim_ += dim;
    ++alive_count_;
    ++structure_version_;
  }

 private:
  static void require_finite(RawKey key, const double* v, int dim) {
    for (int i = 0; i < dim; ++i)
      if (!std::isfinite(v[i]))
        throw Error("canyon::Values: value of " + key_to_string(key) + " is not finite (component " +
                    std::to_string(i) + ")");
  }

  std::vector<double> data_;
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_slots_;
  std::unordered_map<RawKey, std::uint32_t> index_;
  std::size_t hole_size_ = 0;
  std::size_t alive_dim_ = 0;
  std::size_t alive_count_ = 0;
  std::uint64_t structure_version_ = 0;
};

}  // namespace canyon
