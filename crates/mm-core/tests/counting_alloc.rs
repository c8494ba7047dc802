//! The counting allocator counts: the tool every allocation-free test relies on.
use mm_core::testing::{count_allocations, CountingAlloc};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn counting_allocator_sees_a_vec_allocation() {
    let n = count_allocations(|| Vec::<f64>::with_capacity(16));
    assert_eq!(n, 1);
}

#[test]
fn counting_allocator_sees_nothing_for_static_nalgebra() {
    let n = count_allocations(|| {
        let m = nalgebra::Matrix3::new(2.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 4.0);
        m.try_inverse()
    });
    assert_eq!(n, 0);
}
