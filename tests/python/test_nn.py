"""The Python face of the networks: numpy reference forward/backward, files, Adam."""

import numpy as np
import pytest

import copac_cpp


def numpy_forward(mlp, x):
    """Reference forward pass for a relu-hidden, identity-output network."""
    h = x.astype(np.float64)
    n = len(mlp.sizes) - 1
    for layer in range(n):
        h = h @ mlp.weight(layer).T.astype(np.float64) + mlp.bias(layer)
        if layer < n - 1:
            h = np.maximum(h, 0.0)
    return h


def test_forward_and_backward_match_numpy():
    mlp = copac_cpp.Mlp([5, 16, 16, 2], hidden="relu", output="identity", seed=3)
    rng = np.random.default_rng(0)
    x = rng.normal(size=(7, 5)).astype(np.float32)
    np.testing.assert_allclose(mlp.forward(x), numpy_forward(mlp, x), rtol=1e-5, atol=1e-5)
    # dL/dx of L = sum(y) by central differences on the numpy reference
    grad_x = mlp.backward(np.ones((7, 2), dtype=np.float32))
    eps = 1e-3
    numeric = np.zeros_like(x, dtype=np.float64)
    for i in range(x.shape[0]):
        for j in range(x.shape[1]):
            xp, xm = x.astype(np.float64), x.astype(np.float64)
            xp[i, j] += eps
            xm[i, j] -= eps
            numeric[i, j] = (numpy_forward(mlp, xp).sum() - numpy_forward(mlp, xm).sum()) / (2 * eps)
    np.testing.assert_allclose(grad_x, numeric, atol=1e-3)
    assert mlp.gradients.shape == mlp.parameters.shape


def test_bad_shapes_and_values_raise():
    mlp = copac_cpp.Mlp([3, 4, 1])
    with pytest.raises(ValueError, match=r"shape \(batch, 3\)"):
        mlp.forward(np.zeros((2, 4), dtype=np.float32))
    with pytest.raises(ValueError, match="NaN"):
        mlp.forward(np.full((1, 3), np.nan, dtype=np.float32))
    with pytest.raises(ValueError, match="parameters"):
        mlp.parameters = np.zeros(3, dtype=np.float32)
    with pytest.raises(ValueError, match="unknown activation"):
        copac_cpp.Mlp([3, 4, 1], hidden="sigmoid")


def test_save_load_and_corruption(tmp_path):
    mlp = copac_cpp.Mlp([4, 8, 3], hidden="tanh", output="tanh", seed=9)
    path = tmp_path / "net.bin"
    mlp.save(str(path))
    loaded = copac_cpp.Mlp.load(str(path))
    np.testing.assert_array_equal(loaded.parameters, mlp.parameters)
    x = np.ones((2, 4), dtype=np.float32)
    np.testing.assert_array_equal(loaded.forward(x), mlp.forward(x))

    data = path.read_bytes()
    (tmp_path / "short.bin").write_bytes(data[:-10])
    with pytest.raises(RuntimeError, match="truncated"):
        copac_cpp.Mlp.load(str(tmp_path / "short.bin"))
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0xFF
    (tmp_path / "bad.bin").write_bytes(bytes(flipped))
    with pytest.raises(RuntimeError, match="checksum"):
        copac_cpp.Mlp.load(str(tmp_path / "bad.bin"))
    with pytest.raises(RuntimeError, match="no such file"):
        copac_cpp.Mlp.load(str(tmp_path / "missing.bin"))


def test_adam_fits_a_linear_map():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(256, 3)).astype(np.float32)
    y = x @ np.array([[1.0], [-2.0], [0.5]], dtype=np.float32) + 0.3
    mlp = copac_cpp.Mlp([3, 1], seed=0)
    adam = copac_cpp.Adam(mlp, lr=0.05)
    for _ in range(500):
        pred = mlp.forward(x)
        mlp.backward((2.0 / len(x) * (pred - y)).astype(np.float32))
        adam.step(mlp)
    assert float(np.mean((mlp.forward(x) - y) ** 2)) < 1e-4
    assert adam.step_count == 500
    with pytest.raises(ValueError, match="expects"):
        adam.step(copac_cpp.Mlp([3, 2]))
