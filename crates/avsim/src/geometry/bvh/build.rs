//! Building the hierarchy: binned SAH into a binary tree, then collapsed into wide nodes of [`ARITY`] children.

use super::lanes::{fmax, fmin, Node, Tri4, WideNode, ARITY};
use super::{Bvh, BINS, MAX_DEPTH, MAX_LEAF, MAX_SAH_LEAF, TRAVERSAL_COST};
use crate::math::Vec3;

#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    fn grow(&mut self, p: Vec3) {
        self.join(&Bounds { min: p, max: p });
    }

    /// Comparison-based min/max (vertices are finite: no NaN to order).
    #[inline(always)]
    fn join(&mut self, b: &Bounds) {
        self.min = Vec3::new(fmin(self.min.x, b.min.x), fmin(self.min.y, b.min.y), fmin(self.min.z, b.min.z));
        self.max = Vec3::new(fmax(self.max.x, b.max.x), fmax(self.max.y, b.max.y), fmax(self.max.z, b.max.z));
    }

    /// Half the surface area (the constant factor does not matter for the SAH).
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

/// A triangle reference during the build.
#[derive(Clone, Copy)]
struct Item {
    bounds: Bounds,
    centroid: Vec3,
    id: u32,
}

/// A range of triangle references awaiting a decision (split or leaf).
struct Task {
    node: usize,
    start: usize,
    end: usize,
    depth: usize,
}

impl Bvh {
    /// Builds the hierarchy over `triangles` (indices into `positions`, all in range).
    ///
    /// Degenerate triangles are kept (they never report a hit). Cost: O(n log n), a few ms for
    /// 10k triangles on one core.
    pub fn build(positions: &[Vec3], triangles: &[[u32; 3]]) -> Bvh {
        let vertex = |i: u32| positions.get(i as usize).copied().unwrap_or(Vec3::ZERO);
        let n = triangles.len();
        if n == 0 {
            return Bvh { wide_nodes: Vec::new(), wide_depth: 0, tris: Vec::new(), ids: Vec::new() };
        }
        // Build items hold their bounds inline (sequential access while binning and partitioning).
        let mut refs: Vec<Item> = Vec::with_capacity(n);
        for t in triangles {
            let (a, b, c) = (vertex(t[0]), vertex(t[1]), vertex(t[2]));
            let mut bb = Bounds::EMPTY;
            bb.grow(a);
            bb.grow(b);
            bb.grow(c);
            refs.push(Item { bounds: bb, centroid: (bb.min + bb.max) * 0.5, id: refs.len() as u32 });
        }
        let mut nodes = Vec::with_capacity(2 * n.max(1));
        nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
        let mut tasks = vec![Task { node: 0, start: 0, end: n, depth: 0 }];
        while let Some(task) = tasks.pop() {
            let range = &mut refs[task.start..task.end];
            let mut bounds = Bounds::EMPTY;
            let mut cbounds = Bounds::EMPTY;
            for item in range.iter() {
                bounds.join(&item.bounds);
                cbounds.grow(item.centroid);
            }
            let count = range.len();
            let split = if count <= MAX_LEAF || task.depth >= MAX_DEPTH {
                None
            } else {
                Self::choose_split(range, &bounds, &cbounds)
            };
            let left = nodes.len();
            let node = &mut nodes[task.node];
            // Padding by a few ulps makes the slab test exact for rays parallel to a face: an origin
            // on the geometry's bounding plane is strictly inside, one on the padded plane sees no
            // geometry along that axis anyway.
            let pad = |c: Vec3| c.abs() * (8.0 * f32::EPSILON) + Vec3::splat(1e-6);
            node.min = (bounds.min - pad(bounds.min)).to_array();
            node.max = (bounds.max + pad(bounds.max)).to_array();
            let Some(mid) = split else {
                node.first = task.start as u32;
                node.count = count.max(1) as u32;
                if count == 0 {
                    // Only for an empty mesh: an empty box that no ray enters.
                    node.min = [f32::INFINITY; 3];
                    node.max = [f32::NEG_INFINITY; 3];
                    node.count = 0;
                    node.first = u32::MAX;
                }
                continue;
            };
            node.first = left as u32;
            node.count = 0;
            nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
            nodes.push(Node { min: [0.0; 3], first: 0, max: [0.0; 3], count: 0 });
            let mid = task.start + mid;
            tasks.push(Task { node: left, start: task.start, end: mid, depth: task.depth + 1 });
            tasks.push(Task { node: left + 1, start: mid, end: task.end, depth: task.depth + 1 });
        }
        let mut bvh = Bvh {
            wide_nodes: Vec::new(),
            wide_depth: 0,
            tris: Vec::with_capacity(n / 2 + 1),
            ids: Vec::with_capacity(n / 2 + 1),
        };
        // Leaf ranges of `refs` become runs of 4-triangle blocks, in mesh order within a leaf
        // (so the highest lane of a tie is the latest triangle, as the traversal needs).
        let mut leaf = |first: u32, count: u32| -> (u32, u32) {
            let start = bvh.tris.len() as u32;
            let range = refs.get_mut(first as usize..(first + count) as usize).unwrap_or(&mut []);
            range.sort_unstable_by_key(|item| item.id);
            for chunk in range.chunks(4) {
                let mut block = Tri4::default();
                let mut ids = [u32::MAX; 4];
                for (lane, item) in chunk.iter().enumerate() {
                    let r = item.id;
                    let t = triangles[r as usize];
                    block.set(lane, vertex(t[0]), vertex(t[1]), vertex(t[2]));
                    ids[lane] = r;
                }
                bvh.tris.push(block);
                bvh.ids.push(ids);
            }
            (start, bvh.tris.len() as u32 - start)
        };
        (bvh.wide_nodes, bvh.wide_depth) = Self::collapse(&nodes, &mut leaf);
        bvh
    }

    /// Picks a split of `range` by binned SAH and partitions it in place; returns the size of
    /// the left part, or `None` when a leaf is cheaper.
    fn choose_split(range: &mut [Item], bounds: &Bounds, cbounds: &Bounds) -> Option<usize> {
        let count = range.len();
        let extent = cbounds.max - cbounds.min;
        let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bin boundary)
        for axis in 0..3 {
            if extent[axis].partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            let scale = BINS as f32 / extent[axis];
            let bin_of = |c: Vec3| (((c[axis] - cbounds.min[axis]) * scale) as usize).min(BINS - 1);
            let mut bin_bounds = [Bounds::EMPTY; BINS];
            let mut bin_count = [0usize; BINS];
            for item in range.iter() {
                let b = bin_of(item.centroid);
                bin_count[b] += 1;
                bin_bounds[b].join(&item.bounds);
            }
            // Sweep from the right to get the right-side areas, then from the left.
            let mut right_area = [0.0f32; BINS];
            let mut acc = Bounds::EMPTY;
            let mut acc_n = 0;
            let mut right_n = [0usize; BINS];
            for i in (1..BINS).rev() {
                acc.join(&bin_bounds[i]);
                acc_n += bin_count[i];
                right_area[i] = acc.half_area();
                right_n[i] = acc_n;
            }
            let mut acc = Bounds::EMPTY;
            let mut acc_n = 0;
            for i in 1..BINS {
                acc.join(&bin_bounds[i - 1]);
                acc_n += bin_count[i - 1];
                if acc_n == 0 || right_n[i] == 0 {
                    continue;
                }
                let cost = acc.half_area() * acc_n as f32 + right_area[i] * right_n[i] as f32;
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, i));
                }
            }
        }
        let area = bounds.half_area();
        let Some((cost, axis, boundary)) = best else {
            // All centroids coincide: split by object count so the build always progresses.
            return (count > MAX_SAH_LEAF).then_some(count / 2);
        };
        let split_cost = TRAVERSAL_COST * area + cost;
        let leaf_cost = area * count as f32;
        if split_cost >= leaf_cost && count <= MAX_SAH_LEAF {
            return None;
        }
        let scale = BINS as f32 / extent[axis];
        let min = cbounds.min[axis];
        let goes_left = |item: &Item| {
            let c = item.centroid[axis];
            ((((c - min) * scale) as usize).min(BINS - 1)) < boundary
        };
        // In-place partition.
        let mut i = 0;
        let mut j = count;
        while i < j {
            if goes_left(&range[i]) {
                i += 1;
            } else {
                j -= 1;
                range.swap(i, j);
            }
        }
        (i > 0 && i < count).then_some(i).or(Some(count / 2))
    }

    /// Collapses the binary hierarchy into wide nodes: each wide node takes the children of a
    /// binary node, repeatedly opening the inner child of largest area until it has [`ARITY`].
    /// Returns the nodes and the depth (levels of wide nodes).
    fn collapse(bin: &[Node], leaf: &mut impl FnMut(u32, u32) -> (u32, u32)) -> (Vec<WideNode>, usize) {
        // Unused lanes: min = +1e30, max = −1e30, so their entry distance always exceeds their exit
        // (finite values: no NaN even with the 1e30 inverse of a zero direction component).
        let empty = WideNode {
            b: [[1e30; ARITY], [1e30; ARITY], [1e30; ARITY], [-1e30; ARITY], [-1e30; ARITY], [-1e30; ARITY]],
            child: [0; ARITY],
            count: [0; ARITY],
        };
        let mut out = vec![empty];
        let Some(root) = bin.first() else { return (out, 1) };
        if root.count > 0 {
            let mut node = empty;
            node.set(0, root);
            (node.child[0], node.count[0]) = leaf(root.first, root.count);
            out[0] = node;
            return (out, 1);
        }
        let area = |n: &Node| {
            let e = [n.max[0] - n.min[0], n.max[1] - n.min[1], n.max[2] - n.min[2]];
            e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
        };
        let mut work = vec![(0usize, 0usize, 1usize)]; // (binary inner node, wide node, depth)
        let mut depth = 1;
        while let Some((b, o, level)) = work.pop() {
            depth = depth.max(level);
            let first = bin[b].first as usize;
            let mut kids = [0usize; ARITY];
            (kids[0], kids[1]) = (first, first + 1);
            let mut n = 2;
            while n < ARITY {
                let open = (0..n)
                    .filter(|&i| bin[kids[i]].count == 0)
                    .max_by(|&i, &j| area(&bin[kids[i]]).total_cmp(&area(&bin[kids[j]])));
                let Some(i) = open else { break };
                let f = bin[kids[i]].first as usize;
                kids[i] = f;
                kids[n] = f + 1;
                n += 1;
            }
            let mut node = empty;
            for (lane, &k) in kids[..n].iter().enumerate() {
                node.set(lane, &bin[k]);
                if bin[k].count > 0 {
                    (node.child[lane], node.count[lane]) = leaf(bin[k].first, bin[k].count);
                } else {
                    node.child[lane] = out.len() as u32;
                    work.push((k, out.len(), level + 1));
                    out.push(empty);
                }
            }
            out[o] = node;
        }
        (out, depth)
    }
}
