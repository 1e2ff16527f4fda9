//! Image-space pick ids round-trip in both encodings, and overflow is an error.

use proptest::prelude::*;
use riss_math::{MathError, PickId};

#[test]
fn rgb24_uses_the_lectures_8_16_split() {
    let id = PickId {
        node: 3,
        triangle: 0x1234,
    };
    assert_eq!(id.to_rgb24(), Ok([4, 0x12, 0x34]));
    assert_eq!(PickId::from_rgb24([4, 0x12, 0x34]), Some(id));
    // Background (black) decodes to nothing.
    assert_eq!(PickId::from_rgb24([0, 0x12, 0x34]), None);
    let largest = PickId {
        node: PickId::RGB24_MAX_NODE,
        triangle: PickId::RGB24_MAX_TRIANGLE,
    };
    assert_eq!(largest.to_rgb24(), Ok([255, 255, 255]));
    // Too many nodes or triangles for 24 bits: an error, not a silently wrapped id.
    let too_many_nodes = PickId {
        node: 255,
        triangle: 0,
    };
    assert_eq!(
        too_many_nodes.to_rgb24(),
        Err(MathError::PickIdOverflow {
            node: 255,
            triangle: 0
        })
    );
    assert!(
        PickId {
            node: 0,
            triangle: 65_536
        }
        .to_rgb24()
        .is_err()
    );
}

#[test]
fn rg32_holds_large_ids() {
    let id = PickId {
        node: 1_000_000,
        triangle: 4_000_000_000,
    };
    assert_eq!(id.to_rg32(), Ok([1_000_001, 4_000_000_000]));
    assert_eq!(PickId::from_rg32([1_000_001, 4_000_000_000]), Some(id));
    assert_eq!(PickId::from_rg32([0, 17]), None);
    assert!(
        PickId {
            node: u32::MAX,
            triangle: 0
        }
        .to_rg32()
        .is_err()
    );
}

proptest! {
    #[test]
    fn rgb24_round_trips(node in 0u32..=254, triangle in 0u32..=65_535) {
        let id = PickId { node, triangle };
        prop_assert_eq!(PickId::from_rgb24(id.to_rgb24().unwrap()), Some(id));
    }

    #[test]
    fn rg32_round_trips(node in 0u32..u32::MAX, triangle in any::<u32>()) {
        let id = PickId { node, triangle };
        prop_assert_eq!(PickId::from_rg32(id.to_rg32().unwrap()), Some(id));
    }
}
