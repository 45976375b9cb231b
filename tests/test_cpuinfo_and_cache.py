"""Which CPU this is (model name, vendor / family / model / stepping, instruction sets),
and where the user cache lies."""

from __future__ import annotations

from pathlib import Path

from lightgrasp.cpuinfo import parse_cpuinfo, this_cpu

ZEN5_CPU = """processor\t: {n}
vendor_id\t: AuthenticAMD
cpu family\t: 26
model\t\t: 2
model name\t: AMD EPYC
stepping\t: 1
flags\t\t: fpu sse4_2 avx fma avx2 avx512f avx512_vnni avx_vnni avx512_bf16
core id\t\t: {n}
"""
ZEN5 = "\n".join(ZEN5_CPU.format(n=n) for n in range(2))

ZEN1 = (
    ZEN5.replace("26", "23")
    .replace("model\t\t: 2", "model\t\t: 1")
    .replace(" avx512f avx512_vnni avx_vnni avx512_bf16", "")
)

ORIN = """processor\t: 0
Features\t: fp asimd evtstrm aes pmull sha1 sha2 crc32 atomics asimddp
CPU part\t: 0xd42

Model\t: NVIDIA Jetson Orin Nano Developer Kit
"""


def test_two_epycs_of_the_same_name_are_told_apart() -> None:
    a, b = parse_cpuinfo(ZEN5), parse_cpuinfo(ZEN1)
    assert a["model"] == b["model"] == "AMD EPYC"
    assert a["id"] == "AuthenticAMD family 26 model 2 stepping 1"
    assert b["id"] == "AuthenticAMD family 23 model 1 stepping 1"
    assert a["isa"] == ("avx2", "fma", "avx512f", "avx512_vnni", "avx_vnni", "avx512_bf16")
    assert b["isa"] == ("avx2", "fma")
    assert (a["logical"], a["physical"]) == (2, 2)


def test_arm_features_and_no_numbers() -> None:
    info = parse_cpuinfo(ORIN)
    assert info["model"] == "NVIDIA Jetson Orin Nano Developer Kit"
    assert info["id"] is None and info["isa"] == ("asimd", "asimddp")


def test_empty_or_absent(tmp_path: Path) -> None:
    info = parse_cpuinfo("")
    assert info == {"model": None, "logical": None, "physical": None, "id": None, "isa": ()}
    assert this_cpu(tmp_path / "absent") == info
    assert this_cpu()["logical"] is None or this_cpu()["logical"] >= 1


def test_user_cache_dir_follows_xdg(tmp_path: Path, monkeypatch) -> None:
    from lightgrasp.cli.perf_frames import cache_dir
    from lightgrasp.io import user_cache_dir
    from lightgrasp.perception.models.providers import tensorrt_cache_dir

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert user_cache_dir("x") == tmp_path / "lightgrasp" / "x"
    assert cache_dir() == tmp_path / "lightgrasp" / "perf"
    assert tensorrt_cache_dir() == tmp_path / "lightgrasp" / "tensorrt"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert user_cache_dir("x") == Path.home() / ".cache" / "lightgrasp" / "x"
