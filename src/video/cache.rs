//! A bounded cache of decoded pictures, the least recently used dropped first.

use super::Picture;
use std::collections::{HashMap, VecDeque};

/// Decoded pictures by frame index, at most `limit` bytes of them.
pub struct FrameCache {
    limit: usize,
    bytes: usize,
    pictures: HashMap<usize, Picture>,
    /// Frame indices, least recently used first.
    order: VecDeque<usize>,
}

impl FrameCache {
    pub fn new(limit: usize) -> Self {
        Self {
            limit,
            bytes: 0,
            pictures: HashMap::new(),
            order: VecDeque::new(),
        }
    }

    /// The picture of frame `index`, if cached; it becomes the most recently used.
    pub fn get(&mut self, index: usize) -> Option<Picture> {
        let picture = self.pictures.get(&index)?.clone();
        self.touch(index);
        Some(picture)
    }

    /// Keeps `picture` as frame `index`, dropping the least recently used to stay in bounds
    /// (a picture larger than the whole bound is not kept); returns the pictures dropped, so
    /// that their buffers can be written again.
    pub fn put(&mut self, index: usize, picture: Picture) -> Vec<Picture> {
        let size = picture.rgba.len();
        if size > self.limit {
            return vec![picture];
        }
        let mut dropped = Vec::new();
        if let Some(old) = self.pictures.insert(index, picture) {
            self.bytes -= old.rgba.len();
            dropped.push(old);
        }
        self.bytes += size;
        self.touch(index);
        while self.bytes > self.limit {
            let Some(oldest) = self.order.pop_front() else {
                break;
            };
            if let Some(p) = self.pictures.remove(&oldest) {
                self.bytes -= p.rgba.len();
                dropped.push(p);
            }
        }
        dropped
    }

    /// Whether at least half the bound is free (pictures on the way to a frame are kept only
    /// then, so that they never push out the frames around the cursor).
    pub fn has_room(&self) -> bool {
        self.bytes * 2 <= self.limit
    }

    /// Pictures and bytes held.
    pub fn usage(&self) -> (usize, usize) {
        (self.pictures.len(), self.bytes)
    }

    fn touch(&mut self, index: usize) {
        if let Some(k) = self.order.iter().position(|&i| i == index) {
            self.order.remove(k);
        }
        self.order.push_back(index);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(bytes: usize) -> Picture {
        Picture {
            width: 1,
            height: 1,
            rgba: std::sync::Arc::new(vec![0; bytes]),
        }
    }

    #[test]
    fn stays_within_its_bound_and_drops_the_least_recently_used() {
        let mut cache = FrameCache::new(100);
        for k in 0..5 {
            cache.put(k, picture(30));
        }
        assert_eq!(cache.usage(), (3, 90));
        assert!(cache.get(1).is_none());
        assert!(cache.get(2).is_some());
        cache.put(5, picture(30));
        // 3 was the least recently used after 2 was read.
        assert!(cache.get(3).is_none());
        assert!(cache.get(2).is_some());
        cache.put(6, picture(101));
        assert!(cache.get(6).is_none());
    }
}
