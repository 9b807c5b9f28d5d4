"""Files from other labs are untrusted: sizes are checked against bounds and the bytes present
before anything is allocated, and every failure names the file and the field."""

import struct
import zlib

import numpy as np
import pytest

import copac_cpp


def checksummed(magic: bytes, payload: bytes) -> bytes:
    """The project's file layout: magic, version 1, payload size, payload, CRC-32."""
    return magic + struct.pack("<IQ", 1, len(payload)) + payload + struct.pack("<I", zlib.crc32(payload))


def mlp_payload(sizes, parameters: int, floats: int = 0) -> bytes:
    body = struct.pack("<I", len(sizes)) + struct.pack(f"<{len(sizes)}i", *sizes) + struct.pack("<ii", 1, 0)
    return body + struct.pack("<Q", parameters) + b"\0" * (4 * floats)


def test_network_sizes_that_would_overflow_are_refused():
    with pytest.raises(
        ValueError, match=r"MlpSettings.sizes should be at most 134217728 parameters, got \d+ parameters"
    ):
        copac_cpp.Mlp([65536, 65536])
    with pytest.raises(ValueError, match=r"sizes\[1\] should be in \[1, 65536\], got 100000"):
        copac_cpp.Mlp([4, 100000, 1])


def test_crafted_network_files_are_refused_before_allocation(tmp_path):
    huge = tmp_path / "huge.mlp"  # a valid checksum around layer sizes whose count overflows 32 bits
    huge.write_bytes(checksummed(b"COPACMLP", mlp_payload([65536, 65536], 65536 * 65537)))
    with pytest.raises(RuntimeError, match=r"huge\.mlp.*sizes should be at most 134217728 parameters, got 4295032832"):
        copac_cpp.Mlp.load(str(huge))
    short = tmp_path / "short.mlp"  # plausible sizes, but the parameters are not in the file
    short.write_bytes(checksummed(b"COPACMLP", mlp_payload([1000, 1000, 1000], 2002000, floats=10)))
    with pytest.raises(RuntimeError, match=r"short\.mlp.*truncated: 2002000 MLP parameters need"):
        copac_cpp.Mlp.load(str(short))
    good = tmp_path / "good.mlp"
    good.write_bytes(checksummed(b"COPACMLP", mlp_payload([2, 1], 3, floats=3)))
    np.testing.assert_array_equal(copac_cpp.Mlp.load(str(good)).parameters, np.zeros(3))


def test_a_directory_in_place_of_a_file(tmp_path):
    with pytest.raises(RuntimeError, match="is a directory"):
        copac_cpp.Mlp.load(str(tmp_path))
    with pytest.raises(RuntimeError, match="is a directory"):
        copac_cpp.ModularRnn.load(str(tmp_path))


def test_crafted_modular_rnn_files_are_refused(tmp_path):
    def rnn_file(units: int, alpha: float = 0.1, extra: bytes = b"") -> bytes:
        payload = struct.pack("<iiiddiI", 9, 6, units, alpha, 0.1, 2, 1) + struct.pack("<i", 16) + struct.pack("<Q", 0)
        return checksummed(b"COPACRNN", payload + extra)

    for name, data, message in [
        ("big.rnn", rnn_file(100000), "units_per_module should be in"),
        ("nan.rnn", rnn_file(10, alpha=float("nan")), "alpha should be in"),
        ("short.rnn", rnn_file(100), "truncated: a modular RNN of 300 units"),
    ]:
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(RuntimeError, match=message):
            copac_cpp.ModularRnn.load(str(path))
