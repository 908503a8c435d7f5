//! The processor features a build was compiled for, against the processor
//! it runs on.
//!
//! The workspace builds x86-64 code for the `x86-64-v3` level (AVX, AVX2,
//! FMA, BMI1/2, F16C, LZCNT, MOVBE; `.cargo/config.toml`, which says why),
//! as RHEL 10 does for its whole distribution. A processor without them
//! (Intel before Haswell, 2013, and later Atom, Celeron and Pentium parts;
//! AMD before Excavator, 2015) would stop at the first such instruction with
//! `SIGILL`, a crash without a word. The `eom` command and the FMUs' binary
//! check first and say what is missing and how to build for it.
//!
//! Floating-point results do not depend on the level: Rust does not fuse a
//! multiplication and an addition unless asked (`f64::mul_add`), so the
//! same operations are performed in the same order, rounded the same way,
//! with or without AVX (checked: `eom fly`'s files and a 1000-run campaign's
//! table byte for byte the same from both builds, docs/notes/speed-history.md).
//!
//! `std::arch::is_x86_feature_detected!` cannot tell: it answers `true` for
//! every feature the build enables, without asking the processor. So the
//! processor's own list is read, from Linux's `/proc/cpuinfo`.

/// The x86-64 features this build's code may use, each with the name
/// Linux's `/proc/cpuinfo` gives it in its `flags` line (`lzcnt` is AMD's
/// `abm`, SSE3 is `pni`), and whether the build enables it.
fn compiled_features() -> [(&'static str, &'static str, bool); 16] {
    [
        ("sse3", "pni", cfg!(target_feature = "sse3")),
        ("ssse3", "ssse3", cfg!(target_feature = "ssse3")),
        ("sse4.1", "sse4_1", cfg!(target_feature = "sse4.1")),
        ("sse4.2", "sse4_2", cfg!(target_feature = "sse4.2")),
        ("popcnt", "popcnt", cfg!(target_feature = "popcnt")),
        ("cmpxchg16b", "cx16", cfg!(target_feature = "cmpxchg16b")),
        ("avx", "avx", cfg!(target_feature = "avx")),
        ("avx2", "avx2", cfg!(target_feature = "avx2")),
        ("fma", "fma", cfg!(target_feature = "fma")),
        ("bmi1", "bmi1", cfg!(target_feature = "bmi1")),
        ("bmi2", "bmi2", cfg!(target_feature = "bmi2")),
        ("f16c", "f16c", cfg!(target_feature = "f16c")),
        ("lzcnt", "abm", cfg!(target_feature = "lzcnt")),
        ("movbe", "movbe", cfg!(target_feature = "movbe")),
        ("xsave", "xsave", cfg!(target_feature = "xsave")),
        ("avx512f", "avx512f", cfg!(target_feature = "avx512f")),
    ]
}

/// The features this build enables that a processor whose `/proc/cpuinfo`
/// reads `cpuinfo` lacks (its first `flags` line; none missing if it has
/// no such line, as on a system that is not Linux).
pub fn missing_in(cpuinfo: &str) -> Vec<&'static str> {
    let Some(flags) = cpuinfo.lines().find_map(|l| {
        let (key, value) = l.split_once(':')?;
        (key.trim() == "flags").then_some(value)
    }) else {
        return Vec::new();
    };
    let has: Vec<&str> = flags.split_whitespace().collect();
    compiled_features()
        .into_iter()
        .filter(|(_, flag, enabled)| *enabled && !has.contains(flag))
        .map(|(name, _, _)| name)
        .collect()
}

/// The features this build enables that the processor running it lacks
/// (none when `/proc/cpuinfo` cannot be read).
pub fn missing() -> Vec<&'static str> {
    std::fs::read_to_string("/proc/cpuinfo").map(|c| missing_in(&c)).unwrap_or_default()
}

/// What to tell a user whose processor lacks `missing` (not empty).
pub fn message(missing: &[&str]) -> String {
    format!(
        "this build of eom uses processor features this processor lacks: {} (it was built for x86-64-v3, \
         .cargo/config.toml); rebuild it for any x86-64 processor with \
         RUSTFLAGS=\"-C llvm-args=-pre-RA-sched=list-hybrid\" cargo build --release \
         (the same results; the launcher's flights about 10 % slower)",
        missing.join(", ")
    )
}

/// `Err` with [`message`] if the processor lacks a feature this build uses.
pub fn check() -> Result<(), String> {
    let missing = missing();
    if missing.is_empty() { Ok(()) } else { Err(message(&missing)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The flags of an Intel Xeon E5-2680 v2 (Ivy Bridge, 2013): AVX but
    /// not AVX2, FMA, BMI, LZCNT or MOVBE (from its `/proc/cpuinfo`).
    const IVY_BRIDGE: &str = "processor\t: 0\nmodel name\t: Intel(R) Xeon(R) CPU E5-2680 v2 @ 2.80GHz\n\
        flags\t\t: fpu vme de pse tsc msr pae mce cx8 apic sep mtrr pge mca cmov pat pse36 clflush mmx fxsr \
        sse sse2 ss ht syscall nx pdpe1gb rdtscp lm constant_tsc rep_good nopl xtopology cpuid pni pclmulqdq \
        ssse3 cx16 pcid sse4_1 sse4_2 x2apic popcnt tsc_deadline_timer aes xsave avx f16c rdrand hypervisor \
        lahf_lm fsgsbase smep erms xsaveopt\n";

    #[test]
    fn an_older_processor_lacks_what_the_build_enables_beyond_it() {
        let expected: Vec<&str> = ["avx2", "fma", "bmi1", "bmi2", "lzcnt", "movbe", "avx512f"]
            .into_iter()
            .filter(|name| compiled_features().iter().any(|(n, _, on)| n == name && *on))
            .collect();
        assert_eq!(missing_in(IVY_BRIDGE), expected);
        if cfg!(target_feature = "avx2") {
            // the workspace's own build: x86-64-v3
            assert_eq!(missing_in(IVY_BRIDGE), ["avx2", "fma", "bmi1", "bmi2", "lzcnt", "movbe"]);
        }
    }

    #[test]
    fn without_a_flags_line_nothing_is_missing() {
        assert!(missing_in("").is_empty());
        assert!(missing_in("processor : 0\nmodel name : unknown\n").is_empty());
    }

    #[test]
    fn the_message_names_the_features_and_the_rebuild() {
        let m = message(&["avx2", "fma"]);
        assert!(m.contains("avx2, fma"), "{m}");
        assert!(m.contains("RUSTFLAGS="), "{m}");
    }
}
