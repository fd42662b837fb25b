//! The file readers against generated and mutated input: no panic, no allocation larger than
//! the input can justify. The suite runs a few thousand inputs per format; the long run is
//!
//! ```sh
//! GGL_FUZZ_INPUTS=10000000 cargo test --release --workspace --test geometry fuzz -- --nocapture
//! ```
//!
//! (`GGL_FUZZ_SEED` picks another stream). A failure prints the input as hex to reproduce it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use ggl_core::io::{
    NpzArray, PlyEncoding, read_point_cloud_bytes, read_shape_bytes, write_mesh_obj,
    write_mesh_ply, write_npz, write_point_cloud_npy, write_point_cloud_ply, write_point_cloud_xyz,
};
use ggl_core::math::Vector3;
use ggl_core::rng::{GglRng, seeded};
use ggl_core::shape::PointCloud;
use rand::RngExt;

use crate::shapes::box_mesh;

/// The system allocator, remembering per thread the largest single request since the last
/// reset.
struct Watch;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Watch {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

fn note(size: usize) {
    // `try_with`: the slot may be gone while a thread is being torn down.
    let _ = LARGEST.try_with(|l| {
        if size > l.get() {
            l.set(size)
        }
    });
}

#[global_allocator]
static WATCH: Watch = Watch;

/// The largest single allocation a reader may make for an input of `len` bytes: what a parsed
/// record can grow to per input byte (a one-byte PLY record becomes a map of properties), twice
/// over for vector growth, plus a fixed allowance.
fn allowance(len: usize) -> usize {
    (1 << 20) + 512 * len
}

/// Valid files of one format to start the mutations from.
fn seeds(ext: &str) -> Vec<Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    let mesh = box_mesh(Vector3::new(0.5, 0.3, 0.2));
    let cloud = PointCloud::new(
        mesh.vertices.clone(),
        Some(mesh.vertices.iter().map(|v| v.coords.normalize()).collect()),
    )
    .unwrap();
    let bare = PointCloud::new(mesh.vertices.clone(), None).unwrap();
    let file = |name: &str| dir.path().join(name);
    let mut out = Vec::new();
    let mut keep = |name: &str| out.push(std::fs::read(file(name)).unwrap());
    match ext {
        "ply" => {
            for (i, enc) in [
                PlyEncoding::Ascii,
                PlyEncoding::BinaryLittleEndian,
                PlyEncoding::BinaryBigEndian,
            ]
            .into_iter()
            .enumerate()
            {
                write_mesh_ply(&file(&format!("m{i}.ply")), &mesh, enc).unwrap();
                keep(&format!("m{i}.ply"));
                write_point_cloud_ply(&file(&format!("c{i}.ply")), &cloud, enc).unwrap();
                keep(&format!("c{i}.ply"));
            }
        }
        "obj" => {
            write_mesh_obj(&file("m.obj"), &mesh).unwrap();
            keep("m.obj");
            out.push(
                b"# quads, normals, texture coordinates, groups, negative indices\n\
                  mtllib none.mtl\no part\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                  vn 0 0 1\nvt 0 0\ng side\nusemtl red\nf 1/1/1 2/1/1 3/1/1 4/1/1\n\
                  f -4 -3 -2\nl 1 2\np 3\n"
                    .to_vec(),
            );
        }
        "xyz" => {
            write_point_cloud_xyz(&file("c.xyz"), &cloud).unwrap();
            keep("c.xyz");
            write_point_cloud_xyz(&file("b.xyz"), &bare).unwrap();
            keep("b.xyz");
            out.push(b"# comment\n1,2,3\n4 5 6 # end\n\n7\t8\t9\n".to_vec());
        }
        "npy" => {
            write_point_cloud_npy(&file("c.npy"), &cloud).unwrap();
            keep("c.npy");
            write_point_cloud_npy(&file("b.npy"), &bare).unwrap();
            keep("b.npy");
        }
        "npz" => {
            let flat: Vec<f32> = cloud.points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            let n = cloud.points.len() as u64;
            write_npz(
                &file("c.npz"),
                &[
                    NpzArray {
                        name: "points",
                        shape: vec![n, 3],
                        data: &flat,
                    },
                    NpzArray {
                        name: "normals",
                        shape: vec![n, 3],
                        data: &flat,
                    },
                ],
            )
            .unwrap();
            keep("c.npz");
        }
        _ => unreachable!(),
    }
    out
}

/// Numbers that break careless readers, as text.
const NASTY_TEXT: &[&str] = &[
    "0",
    "-1",
    "1",
    "3",
    "255",
    "256",
    "65536",
    "4294967295",
    "4294967296",
    "1000000000000",
    "99999999999999999999",
    "-2147483648",
    "nan",
    "inf",
    "-inf",
    "1e39",
    "-0",
    "1e-45",
    "",
    "0x10",
    "1.5",
];

/// Numbers that break careless readers, as binary words.
const NASTY_WORDS: &[u64] = &[
    0,
    1,
    0xff,
    0xffff,
    0x7fff_ffff,
    0xffff_ffff,
    0x8000_0000,
    1_000_000_000_000,
    u64::MAX,
];

/// One to four stacked mutations of `input` (or of `input` spliced with `other`).
fn mutate(rng: &mut GglRng, input: &[u8], other: &[u8]) -> Vec<u8> {
    let mut b = input.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let len = b.len();
        let at = if len == 0 {
            0
        } else {
            rng.random_range(0..len)
        };
        match rng.random_range(0..9) {
            0 if len > 0 => b[at] ^= 1 << rng.random_range(0..8),
            1 if len > 0 => {
                b[at] = [0, 0xff, 0x7f, 0x80, b'\n', b' ', b'-'][rng.random_range(0..7)]
            }
            2 => {
                let n = rng.random_range(1..16);
                let bytes: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                b.splice(at..at, bytes);
            }
            3 if len > 0 => {
                let end = (at + rng.random_range(1..64)).min(len);
                b.drain(at..end);
            }
            4 if len > 0 => {
                let end = (at + rng.random_range(1..256)).min(len);
                let chunk = b[at..end].to_vec();
                b.splice(at..at, chunk);
            }
            5 => b.truncate(at),
            6 => {
                // Replace the run of digits at (or after) `at` with a nasty number.
                if let Some(start) = (at..len).find(|&i| b[i].is_ascii_digit()) {
                    let end = (start..len)
                        .find(|&i| !b[i].is_ascii_digit() && b[i] != b'.')
                        .unwrap_or(len);
                    let nasty = NASTY_TEXT[rng.random_range(0..NASTY_TEXT.len())];
                    b.splice(start..end, nasty.bytes());
                }
            }
            7 if len >= 8 => {
                let word = NASTY_WORDS[rng.random_range(0..NASTY_WORDS.len())];
                let width = [1, 2, 4, 8][rng.random_range(0..4)];
                let at = at.min(len - width);
                let bytes = if rng.random() {
                    word.to_le_bytes()
                } else {
                    word.to_be_bytes()
                };
                b[at..at + width].copy_from_slice(&bytes[..width]);
            }
            8 if !other.is_empty() => {
                let cut = rng.random_range(0..other.len());
                b.truncate(at);
                b.extend_from_slice(&other[cut..]);
            }
            _ => {}
        }
    }
    b
}

/// Counts of one format's run.
#[derive(Debug, Default)]
struct Tally {
    inputs: u64,
    accepted: u64,
    slowest: Duration,
    largest_ratio: f64,
}

/// Feed `inputs` generated and mutated inputs of format `ext` to both readers; fail on the first
/// panic or oversized allocation.
fn fuzz(ext: &str, inputs: u64, seed: u64) -> Tally {
    let seeds = seeds(ext);
    let name = format!("fuzz.{ext}");
    let name = Path::new(&name);
    let mut rng = seeded(seed);
    let mut tally = Tally::default();
    let mut corpus: Vec<Vec<u8>> = seeds.clone();
    for i in 0..inputs {
        let input = match i % 16 {
            // Pure noise now and then, the rest mutations of seeds or of earlier mutants.
            0 => (0..rng.random_range(0..128))
                .map(|_| rng.random())
                .collect(),
            _ => {
                let a = &corpus[rng.random_range(0..corpus.len())];
                let b = &seeds[rng.random_range(0..seeds.len())];
                mutate(&mut rng, a, b)
            }
        };
        LARGEST.with(|l| l.set(0));
        let started = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let shape = read_shape_bytes(name, &input).is_ok();
            let cloud = read_point_cloud_bytes(name, &input).is_ok();
            shape || cloud
        }));
        let took = started.elapsed();
        let largest = LARGEST.with(|l| l.get());
        let hex = || -> String { input.iter().map(|b| format!("{b:02x}")).collect() };
        let accepted = outcome.unwrap_or_else(|_| panic!("{ext}: a reader panicked on {}", hex()));
        assert!(
            largest <= allowance(input.len()),
            "{ext}: a {largest}-byte allocation for a {}-byte input {}",
            input.len(),
            hex()
        );
        tally.inputs += 1;
        tally.accepted += accepted as u64;
        tally.slowest = tally.slowest.max(took);
        tally.largest_ratio = tally
            .largest_ratio
            .max(largest as f64 / input.len().max(1) as f64);
        // Keep some accepted mutants as new starting points (a bounded corpus).
        if accepted && corpus.len() < 256 && rng.random_range(0..8) == 0 {
            corpus.push(input);
        }
    }
    tally
}

fn inputs() -> u64 {
    std::env::var("GGL_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000)
}

fn run(ext: &str) {
    let seed = std::env::var("GGL_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let started = Instant::now();
    let t = fuzz(ext, inputs(), seed);
    println!(
        "fuzz {ext}: {} inputs, {} read as a shape or cloud, no panic, slowest {:.1} ms, largest \
         allocation {:.0}x its input, {:.0} s",
        t.inputs,
        t.accepted,
        t.slowest.as_secs_f64() * 1e3,
        t.largest_ratio,
        started.elapsed().as_secs_f64()
    );
    assert_eq!(t.inputs, inputs());
    assert!(t.accepted > 0, "{ext}: no input was read at all: {t:?}");
}

#[test]
fn fuzz_ply() {
    run("ply");
}

#[test]
fn fuzz_obj() {
    run("obj");
}

#[test]
fn fuzz_xyz() {
    run("xyz");
}

#[test]
fn fuzz_npy() {
    run("npy");
}

#[test]
fn fuzz_npz() {
    run("npz");
}

#[test]
fn a_header_that_claims_a_trillion_vertices_is_an_error() {
    for text in [
        "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n",
        "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0\0\0\0\0\0\0\0\0",
        "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement junk 1000000000000\nend_header\n\0\0\0\0\0\0\0\0\0\0\0\0",
    ] {
        LARGEST.with(|l| l.set(0));
        let err = read_shape_bytes(Path::new("big.ply"), text.as_bytes()).unwrap_err();
        assert!(err.to_string().contains("big.ply"), "{err}");
        assert!(LARGEST.with(|l| l.get()) <= allowance(text.len()));
    }
    // An .npy whose header-length field claims 4 GB.
    let mut npy = b"\x93NUMPY\x02\x00".to_vec();
    npy.extend_from_slice(&u32::MAX.to_le_bytes());
    npy.extend_from_slice(b"{'descr': '<f4'}");
    LARGEST.with(|l| l.set(0));
    let err = read_point_cloud_bytes(Path::new("big.npy"), &npy).unwrap_err();
    assert!(err.to_string().contains("big.npy"), "{err}");
    assert!(LARGEST.with(|l| l.get()) <= allowance(npy.len()));
}
