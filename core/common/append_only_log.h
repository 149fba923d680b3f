// AppendOnlyLog<T>: a sequence that one thread (the writer) appends to and
// that other threads read through immutable prefix views, without locks.
//
// Elements live in fixed-capacity chunks that never move. A View holds
// shared references to the chunks and the element count at the time it was
// taken; the writer only ever constructs elements past every view's count,
// and never changes an element once appended, so a view stays valid and
// constant while the writer goes on. Taking a view costs one shared_ptr copy
// per chunk (size / kChunkSize), whatever the elements' size: the mapping
// loop publishes its trajectory this way instead of copying it.
//
// Thread-safety: push_back, clear, Snapshot and the element accessors of the
// log belong to the writer thread. A View is immutable and may be read from
// any thread; hand it over through a release/acquire publication (e.g. an
// atomic shared_ptr, daemon's Snapshot<T>), which orders the writer's element
// construction before the reader's accesses.
//
// Copying a log (on the writer thread) shares its chunks; the partly filled
// last chunk is copied by whichever copy appends to it first, so two copies
// never write into the same chunk.
#ifndef SEEKMAP_CORE_COMMON_APPEND_ONLY_LOG_H_
#define SEEKMAP_CORE_COMMON_APPEND_ONLY_LOG_H_

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "core/common/check.h"

namespace seekmap {

template <typename T, size_t kChunkSize = 1024>
class AppendOnlyLog {
  static_assert(kChunkSize > 0);

  // Raw storage for kChunkSize elements, `count` of them constructed.
  class Chunk {
   public:
    Chunk() = default;
    Chunk(const Chunk&) = delete;
    Chunk& operator=(const Chunk&) = delete;
    ~Chunk() {
      for (size_t i = 0; i < count_; ++i) at(i).~T();
    }
    const T& at(size_t i) const { return *std::launder(reinterpret_cast<const T*>(slot(i))); }
    T& at(size_t i) { return *std::launder(reinterpret_cast<T*>(slot(i))); }
    size_t count() const { return count_; }
    void Append(T value) {
      SEEKMAP_DCHECK(count_ < kChunkSize);
      new (slot(count_)) T(std::move(value));
      ++count_;
    }

   private:
    const std::byte* slot(size_t i) const { return storage_ + i * sizeof(T); }
    std::byte* slot(size_t i) { return storage_ + i * sizeof(T); }
    alignas(T) std::byte storage_[kChunkSize * sizeof(T)];
    size_t count_ = 0;
  };

 public:
  // An immutable prefix of a log; cheap to copy (shares the chunks).
  class View {
   public:
    View() = default;
    size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    const T& operator[](size_t i) const {
      SEEKMAP_DCHECK(i < size_);
      return chunks_[i / kChunkSize]->at(i % kChunkSize);
    }
    const T& back() const { return (*this)[size_ - 1]; }

    class const_iterator {
     public:
      using value_type = T;
      using difference_type = std::ptrdiff_t;
      const_iterator() = default;
      const_iterator(const View* view, size_t i) : view_(view), i_(i) {}
      const T& operator*() const { return (*view_)[i_]; }
      const T* operator->() const { return &(*view_)[i_]; }
      const_iterator& operator++() {
        ++i_;
        return *this;
      }
      const_iterator operator++(int) {
        const_iterator old = *this;
        ++i_;
        return old;
      }
      bool operator==(const const_iterator& o) const { return i_ == o.i_; }

     private:
      const View* view_ = nullptr;
      size_t i_ = 0;
    };
    const_iterator begin() const { return {this, 0}; }
    const_iterator end() const { return {this, size_}; }

   private:
    friend class AppendOnlyLog;
    std::vector<std::shared_ptr<const Chunk>> chunks_;
    size_t size_ = 0;
  };

  AppendOnlyLog() = default;
  AppendOnlyLog(const AppendOnlyLog& other)
      : chunks_(other.chunks_), size_(other.size_), tail_shared_(true) {
    other.tail_shared_ = true;
  }
  AppendOnlyLog& operator=(const AppendOnlyLog& other) {
    if (this != &other) {
      chunks_ = other.chunks_;
      size_ = other.size_;
      tail_shared_ = true;
      other.tail_shared_ = true;
    }
    return *this;
  }
  AppendOnlyLog(AppendOnlyLog&& other) noexcept
      : chunks_(std::move(other.chunks_)),
        size_(std::exchange(other.size_, 0)),
        tail_shared_(std::exchange(other.tail_shared_, false)) {}
  AppendOnlyLog& operator=(AppendOnlyLog&& other) noexcept {
    chunks_ = std::move(other.chunks_);
    other.chunks_.clear();
    size_ = std::exchange(other.size_, 0);
    tail_shared_ = std::exchange(other.tail_shared_, false);
    return *this;
  }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](size_t i) const {
    SEEKMAP_DCHECK(i < size_);
    return chunks_[i / kChunkSize]->at(i % kChunkSize);
  }
  const T& back() const { return (*this)[size_ - 1]; }

  void push_back(T value) {
    if (size_ % kChunkSize == 0) {
      chunks_.push_back(std::make_shared<Chunk>());
      tail_shared_ = false;
    } else if (tail_shared_) {
      // Another copy of this log may append into the same chunk: take a
      // private copy of its elements first.
      const Chunk& shared = *chunks_.back();
      auto own = std::make_shared<Chunk>();
      for (size_t i = 0; i < shared.count(); ++i) own->Append(shared.at(i));
      chunks_.back() = std::move(own);
      tail_shared_ = false;
    }
    chunks_.back()->Append(std::move(value));
    ++size_;
  }

  // Empties this log; views taken before keep their elements.
  void clear() {
    chunks_.clear();
    size_ = 0;
    tail_shared_ = false;
  }

  View Snapshot() const {
    View view;
    view.chunks_.assign(chunks_.begin(), chunks_.end());
    view.size_ = size_;
    return view;
  }

 private:
  std::vector<std::shared_ptr<Chunk>> chunks_;
  size_t size_ = 0;
  // The last chunk is shared with a copy of this log (mutable: copying a
  // const log marks the source too).
  mutable bool tail_shared_ = false;
};

}  // namespace seekmap

#endif  // SEEKMAP_CORE_COMMON_APPEND_ONLY_LOG_H_
