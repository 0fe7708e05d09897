"""`wingman export --onnx` and `--torch` against Wingman's own forward pass (wingman.Policy).

The same observations go through the checkpoint in Wingman (C++ forward), through the exported
ONNX model (evaluated by the small NumPy interpreter below: python3-onnx 1.12 has no reference
evaluator) and through the exported PyTorch module; Q values, logits, values and greedy actions
must agree to 1e-5. The ONNX model must pass onnx.checker.
"""
import importlib.util
import os
import subprocess

import numpy as np
import pytest

import wingman
from conftest import write_wnet

onnx = pytest.importorskip("onnx")
from onnx import numpy_helper  # noqa: E402

WINGMAN = os.environ.get("WINGMAN_BINARY", "build/wingman")

ARCHITECTURES = {
    "q": "mlp-v1 in=14 hidden=32,16 act=relu head=q actions=5",
    "dueling": "mlp-v1 in=14 hidden=32,16 act=relu head=dueling actions=5",
    "q-tanh-linear": "mlp-v1 in=3 hidden= act=tanh head=q actions=5",
    "ac-shared": "ac-v1 in=14 hidden=32,16 act=tanh trunk=shared lstm=0 actions=5",
    "ac-separate": "ac-v1 in=14 hidden=24 act=relu trunk=separate lstm=0 actions=5",
}


def parameter_count(arch):
    fields = dict(f.split("=", 1) for f in arch.split()[1:])
    obs_dim, actions = int(fields["in"]), int(fields["actions"])
    hidden = [int(h) for h in fields["hidden"].split(",") if h]

    def tower(outs):
        n, width = 0, obs_dim
        for h in hidden:
            n, width = n + width * h + h, h
        return n + width * outs + outs

    if arch.startswith("mlp"):
        return tower(actions + (1 if fields["head"] == "dueling" else 0))
    if fields["trunk"] == "shared":
        return tower(actions + 1)
    return tower(actions) + tower(1)


def run_onnx(model, obs):
    """A NumPy interpreter of the operators `wingman export --onnx` emits (opset 13)."""
    values = {t.name: numpy_helper.to_array(t) for t in model.graph.initializer}
    values[model.graph.input[0].name] = obs
    for node in model.graph.node:
        x = [values[i] for i in node.input]
        attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        op = node.op_type
        if op == "Gemm":
            assert attrs.get("transA", 0) == 0 and attrs.get("transB", 0) == 0
            y = attrs.get("alpha", 1.0) * (x[0] @ x[1]) + attrs.get("beta", 1.0) * x[2]
        elif op == "Relu":
            y = np.maximum(x[0], 0)
        elif op == "Tanh":
            y = np.tanh(x[0])
        elif op == "Identity":
            y = x[0]
        elif op == "Slice":
            (start,), (end,), (axis,) = x[1], x[2], x[3]
            y = np.take(x[0], np.arange(start, end), axis=int(axis))
        elif op == "ReduceMean":
            y = x[0].mean(axis=tuple(attrs["axes"]), keepdims=bool(attrs.get("keepdims", 1)))
        elif op == "Sub":
            y = x[0] - x[1]
        elif op == "Add":
            y = x[0] + x[1]
        elif op == "Squeeze":
            y = np.squeeze(x[0], axis=tuple(int(a) for a in x[1]))
        elif op == "ArgMax":
            assert attrs.get("select_last_index", 0) == 0
            y = np.argmax(x[0], axis=attrs.get("axis", 0))
            if attrs.get("keepdims", 1):
                y = np.expand_dims(y, attrs.get("axis", 0))
        else:
            raise AssertionError(f"operator {op} is not interpreted by this test")
        values[node.output[0]] = y.astype(np.int64 if op == "ArgMax" else np.float32)
    return {o.name: values[o.name] for o in model.graph.output}


def load_module(path):
    spec = importlib.util.spec_from_file_location("exported_policy", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def observations(obs_dim, small_config):
    rng = np.random.default_rng(7)
    rows = [rng.uniform(-1, 1, (64, obs_dim)).astype(np.float32)]
    if obs_dim == 14:  # the environment's own observations too
        batch = wingman.EnvBatch(num_envs=32, seed=3, config=small_config)
        obs, _ = batch.reset()
        rows.append(obs.copy())
        for _ in range(10):
            obs, *_ = batch.step(rng.integers(0, 5, 32))
        rows.append(obs.copy())
    return np.concatenate(rows)


def export(kind, checkpoint, out):
    r = subprocess.run([WINGMAN, "export", kind, checkpoint, "--out", out], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.parametrize("name", sorted(ARCHITECTURES))
def test_onnx_and_torch_exports_match_wingmans_forward_pass(name, tmp_path, small_config):
    torch = pytest.importorskip("torch")
    arch = ARCHITECTURES[name]
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    params = rng.normal(0, 0.4, parameter_count(arch)).astype(np.float32)
    ckpt = write_wnet(tmp_path / "net.wnet", arch, params)
    policy = wingman.Policy.load(ckpt)
    obs = observations(policy.obs_dim, small_config)

    model_path = export("--onnx", ckpt, str(tmp_path / "policy.onnx"))
    model = onnx.load(model_path)
    onnx.checker.check_model(model, full_check=True)
    assert model.opset_import[0].version == 13
    got = run_onnx(model, obs)

    module = load_module(export("--torch", ckpt, str(tmp_path / "policy.py")))
    net = module.load()
    with torch.no_grad():
        out = net(torch.from_numpy(obs))
        actions_torch = net.act(torch.from_numpy(obs)).numpy()

    actions = policy.act(obs)
    np.testing.assert_array_equal(got["action"], actions)
    np.testing.assert_array_equal(actions_torch, actions)
    if policy.kind == "q":
        q = policy.q_values(obs)
        np.testing.assert_allclose(got["q_values"], q, rtol=0, atol=1e-5)
        np.testing.assert_allclose(out.numpy(), q, rtol=0, atol=1e-5)
    else:
        logits, value = policy.logits(obs), policy.value(obs)
        np.testing.assert_allclose(got["logits"], logits, rtol=0, atol=1e-5)
        np.testing.assert_allclose(got["value"], value, rtol=0, atol=1e-5)
        np.testing.assert_allclose(out[0].numpy(), logits, rtol=0, atol=1e-5)
        np.testing.assert_allclose(out[1].numpy(), value, rtol=0, atol=1e-5)
    # The state dict round-trips through torch.save (what a PyTorch user keeps).
    torch.save(net.state_dict(), tmp_path / "policy.pt")
    again = module.WingmanPolicy()
    again.load_state_dict(torch.load(tmp_path / "policy.pt"))
    with torch.no_grad():
        np.testing.assert_array_equal(again.act(torch.from_numpy(obs)).numpy(), actions)


def test_policy_acts_greedily_and_samples_from_an_actor_critic(tmp_path):
    arch = ARCHITECTURES["ac-shared"]
    params = np.random.default_rng(1).normal(0, 0.5, parameter_count(arch)).astype(np.float32)
    policy = wingman.Policy.load(write_wnet(tmp_path / "ac.wnet", arch, params))
    obs = np.random.default_rng(2).uniform(-1, 1, (1, 14)).astype(np.float32)
    p = policy.probabilities(obs)[0]
    assert policy.act(obs[0]) == int(np.argmax(p))
    draws = policy.act(np.repeat(obs, 20000, axis=0), sample=True, rng=3)
    freq = np.bincount(draws, minlength=5) / draws.size
    np.testing.assert_allclose(freq, p, atol=0.015)  # 20000 draws: std <= 0.0036


def test_bad_checkpoints_are_rejected_with_the_reason(tmp_path):
    lstm = "ac-v1 in=14 hidden=8 act=tanh trunk=shared lstm=4 actions=5"
    # LSTM parameters: 4H x (in + H) + 4H; the head reads the H outputs.
    n = 14 * 8 + 8 + 4 * 4 * (8 + 4) + 4 * 4 + 4 * 6 + 6
    ckpt = write_wnet(tmp_path / "lstm.wnet", lstm, np.zeros(n, np.float32))
    r = subprocess.run([WINGMAN, "export", "--onnx", ckpt, "--out", str(tmp_path / "x.onnx")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "recurrent" in r.stderr
    assert not (tmp_path / "x.onnx").exists()
    broken = tmp_path / "broken.wnet"
    broken.write_bytes(b"WNGMNET\0garbage")
    r = subprocess.run([WINGMAN, "export", "--torch", str(broken), "--out", str(tmp_path / "p.py")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "broken.wnet" in r.stderr
    with pytest.raises(wingman.CheckpointError, match="broken.wnet"):
        wingman.Policy.load(broken)
    with pytest.raises(FileNotFoundError, match="missing.wnet"):
        wingman.Policy.load(tmp_path / "missing.wnet")
