//! What a built `.so` asks of the machine that loads it: the shared libraries it needs and
//! the newest glibc symbol version among its references (the oldest glibc it runs on), and
//! the check that both stay within a glibc floor.

use object::elf;
use object::read::elf::ElfFile64;
use object::Endianness;

pub struct Report {
    pub needed: Vec<String>,
    pub newest_glibc: Option<String>,
}

/// The C library family: the shared objects every glibc system has, whatever else is
/// installed (`NEEDED` entries outside it, such as libgcc_s or libstdc++, are refused).
pub const C_LIBRARY_FAMILY: &[&str] = &[
    "libc.so.6",
    "libm.so.6",
    "libpthread.so.0",
    "libdl.so.2",
    "librt.so.1",
    "ld-linux-x86-64.so.2",
];

fn glibc_version(name: &str) -> Option<Vec<u32>> {
    let version = name.strip_prefix("GLIBC_")?;
    version.split('.').map(|part| part.parse().ok()).collect()
}

pub fn report(library: &[u8]) -> Result<Report, String> {
    let file = ElfFile64::<Endianness>::parse(library)
        .map_err(|e| format!("not a 64-bit ELF file: {e}"))?;
    let endian = file.endian();
    let sections = file.elf_section_table();
    let dynamic = sections
        .dynamic_table(endian, library)
        .map_err(|e| e.to_string())?;
    let mut needed = Vec::new();
    for entry in &dynamic {
        if entry.tag == elf::DT_NEEDED as elf::DynamicTag {
            let name = dynamic.string(entry).map_err(|e| e.to_string())?;
            needed.push(String::from_utf8_lossy(name).into_owned());
        }
    }
    let mut versions: Vec<(Vec<u32>, String)> = Vec::new();
    if let Some((mut needs, link)) = sections
        .gnu_verneed(endian, library)
        .map_err(|e| e.to_string())?
    {
        let strings = sections
            .strings(endian, library, link)
            .map_err(|e| e.to_string())?;
        while let Some((_need, mut auxiliaries)) = needs.next().map_err(|e| e.to_string())? {
            while let Some(aux) = auxiliaries.next().map_err(|e| e.to_string())? {
                let name =
                    String::from_utf8_lossy(aux.name(endian, strings).map_err(|e| e.to_string())?)
                        .into_owned();
                if let Some(v) = glibc_version(&name) {
                    versions.push((v, name));
                }
            }
        }
    }
    versions.sort();
    Ok(Report {
        needed,
        newest_glibc: versions.pop().map(|(_, name)| name),
    })
}

impl Report {
    /// One line of facts for the packager's output.
    pub fn summary(&self) -> String {
        format!(
            "needs {}; newest glibc symbol version {}",
            self.needed.join(", "),
            self.newest_glibc.as_deref().unwrap_or("none")
        )
    }

    /// Whether the binary loads on every glibc from `floor` ("2.17") on: no symbol version
    /// newer than `GLIBC_<floor>`, and no shared library outside the C library family.
    pub fn check_floor(&self, floor: &str) -> Result<(), String> {
        let limit = glibc_version(&format!("GLIBC_{floor}"))
            .ok_or_else(|| format!("'{floor}' is not a glibc version"))?;
        let mut problems = Vec::new();
        if let Some(newest) = &self.newest_glibc {
            if glibc_version(newest).is_some_and(|v| v > limit) {
                problems.push(format!("references {newest}, newer than GLIBC_{floor}"));
            }
        }
        let foreign: Vec<&str> = self
            .needed
            .iter()
            .map(String::as_str)
            .filter(|name| !C_LIBRARY_FAMILY.contains(name))
            .collect();
        if !foreign.is_empty() {
            problems.push(format!(
                "needs {} outside the C library family ({})",
                foreign.join(", "),
                C_LIBRARY_FAMILY.join(", ")
            ));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "exceeds the glibc {floor} floor: {}",
                problems.join("; ")
            ))
        }
    }
}

/// A report as the tests write one.
#[cfg(test)]
pub fn stand_in(needed: &[&str], newest: &str) -> Report {
    Report {
        needed: needed.iter().map(|s| s.to_string()).collect(),
        newest_glibc: Some(newest.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::stand_in as report;

    const FAMILY: &[&str] = &["libm.so.6", "libpthread.so.0", "libc.so.6", "libdl.so.2"];

    #[test]
    fn a_binary_within_the_floor_passes() {
        assert_eq!(report(FAMILY, "GLIBC_2.14").check_floor("2.17"), Ok(()));
        assert_eq!(report(FAMILY, "GLIBC_2.17").check_floor("2.17"), Ok(()));
    }

    #[test]
    fn a_newer_symbol_version_fails_compared_as_numbers_not_text() {
        let error = report(FAMILY, "GLIBC_2.34")
            .check_floor("2.17")
            .unwrap_err();
        assert!(
            error.contains("GLIBC_2.34, newer than GLIBC_2.17"),
            "{error}"
        );
        // 2.3 < 2.17 < 2.100 numerically, while "2.3" > "2.17" as text.
        assert_eq!(report(FAMILY, "GLIBC_2.3").check_floor("2.17"), Ok(()));
        assert!(report(FAMILY, "GLIBC_2.100").check_floor("2.17").is_err());
    }

    #[test]
    fn a_library_outside_the_c_library_family_fails() {
        let error = report(&["libc.so.6", "libgcc_s.so.1"], "GLIBC_2.14")
            .check_floor("2.17")
            .unwrap_err();
        assert!(error.contains("needs libgcc_s.so.1 outside"), "{error}");
    }

    #[test]
    fn todays_native_build_is_refused_on_both_counts() {
        let native = report(&["libgcc_s.so.1", "libm.so.6", "libc.so.6"], "GLIBC_2.34");
        let error = native.check_floor("2.17").unwrap_err();
        assert!(
            error.contains("GLIBC_2.34") && error.contains("libgcc_s.so.1"),
            "{error}"
        );
    }
}
