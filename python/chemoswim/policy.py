"""chemoswim policy files (``assets/policies/*.json``, written by ``chemoswim train``) in Python.

:class:`NumpyPolicy` is the actor (and critic) of a policy file as a NumPy forward pass, the same
numbers as the Rust one to rounding; :func:`export_policy` writes weights trained in Python back to
the file format the CLI and the browser load (checked by the Rust loader before it is returned);
:func:`to_torch` and :func:`from_torch` convert to and from a PyTorch ``nn.Module`` when torch is
installed.

The format (version 1): ``observation_size``, ``action_space`` (``{"continuous": n}`` or
``{"discrete": k}``), ``hidden`` sizes, ``activation`` "tanh" (hidden layers; the output layer is
linear), ``obs_norm`` (null or mean/var/count/clip/epsilon: ``x' = clip((x - mean) /
sqrt(var + epsilon), +-clip)``, only clipped when ``count`` is 0), ``actor`` and ``critic`` layers
(``weights`` ``[out][in]``, as ``torch.nn.Linear.weight``, and ``bias``), ``log_std`` (n entries,
or none for a discrete policy) and a free-form ``meta`` object.
"""

import json
import os

import numpy as np

from . import _native

FORMAT = "chemoswim-policy"
VERSION = 1


def shipped_policy(name):
    """The shipped policy ``name`` (e.g. ``"flagellar9-propel"``) as a :class:`NumpyPolicy`."""
    return NumpyPolicy.from_json(_native.shipped_policy(name))


def shipped_policy_names():
    """Names of the policies shipped in the package."""
    return list(_native.shipped_policy_names())


def load_policy(path):
    """A policy file as a :class:`NumpyPolicy` (checked by the Rust loader first)."""
    with open(path, encoding="utf-8") as f:
        return NumpyPolicy.from_json(f.read())


def _layers(net):
    return [(np.asarray(l["weights"], dtype=np.float64), np.asarray(l["bias"], dtype=np.float64)) for l in net["layers"]]


def _forward(layers, x):
    for i, (w, b) in enumerate(layers):
        x = x @ w.T + b
        if i + 1 < len(layers):
            x = np.tanh(x)
    return x


class NumpyPolicy:
    """A policy file as NumPy arrays: ``actor`` and ``critic`` are lists of ``(weights, bias)``
    (weights ``(out, in)``); observations may be one vector or a batch ``(B, n)``."""

    def __init__(self, doc):
        if not isinstance(doc, dict):
            raise TypeError("a policy document is a dict (the parsed JSON)")
        # the Rust loader names the field at fault in a bad document
        _native.RustPolicy(json.dumps(doc))
        self.observation_size = int(doc["observation_size"])
        ((kind, size),) = doc["action_space"].items()
        self.action_kind, self.action_size = kind, int(size)
        self.hidden = list(doc["hidden"])
        self.obs_norm = doc.get("obs_norm")
        self.actor = _layers(doc["actor"])
        self.critic = None if doc.get("critic") is None else _layers(doc["critic"])
        self.log_std = np.asarray(doc.get("log_std", []), dtype=np.float64)
        self.meta = dict(doc.get("meta", {}))

    @classmethod
    def from_json(cls, text):
        """Parses a policy document."""
        return cls(json.loads(text))

    def normalize(self, obs):
        """The observation as the networks see it (the frozen normaliser of the file)."""
        x = np.asarray(obs, dtype=np.float64)
        if x.shape[-1] != self.observation_size:
            raise ValueError(f"observation has {x.shape[-1]} entries, expected {self.observation_size}")
        n = self.obs_norm
        if n is None:
            return x
        clip = float(n.get("clip", 10.0))
        if float(n["count"]) == 0.0:
            return np.clip(x, -clip, clip)
        mean = np.asarray(n["mean"], dtype=np.float64)
        var = np.asarray(n["var"], dtype=np.float64)
        eps = float(n.get("epsilon", 1e-8))
        return np.clip((x - mean) / np.sqrt(var + eps), -clip, clip)

    def actor_output(self, obs):
        """Raw actor outputs: action means (continuous) or logits (discrete)."""
        return _forward(self.actor, self.normalize(obs))

    def act(self, obs, deterministic=True, rng=None):
        """The action: greedy (the clipped mean, or the argmax index) or sampled with ``rng``
        (a ``numpy.random.Generator``) as during training."""
        y = self.actor_output(obs)
        if self.action_kind == "continuous":
            if not deterministic:
                rng = np.random.default_rng() if rng is None else rng
                y = y + np.exp(self.log_std) * rng.standard_normal(y.shape)
            return np.clip(y, -1.0, 1.0)
        if deterministic:
            return np.argmax(y, axis=-1)
        rng = np.random.default_rng() if rng is None else rng
        z = np.exp(y - y.max(axis=-1, keepdims=True))
        p = z / z.sum(axis=-1, keepdims=True)
        if p.ndim == 1:
            return int(rng.choice(len(p), p=p))
        return np.array([rng.choice(p.shape[-1], p=row) for row in p])

    def value(self, obs):
        """The critic's value (None without a critic)."""
        if self.critic is None:
            return None
        return _forward(self.critic, self.normalize(obs))[..., 0]

    def to_dict(self):
        """The policy document."""
        return export_policy(
            self.actor,
            log_std=self.log_std if self.action_kind == "continuous" else None,
            action_space=(self.action_kind, self.action_size),
            obs_norm=self.obs_norm,
            critic=self.critic,
            meta=self.meta,
        )


def _net(layers, what):
    out = []
    for l, (w, b) in enumerate(layers):
        w = np.asarray(w, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        if w.ndim != 2 or b.shape != (w.shape[0],):
            raise ValueError(f"{what} layer {l}: weights must be (out, in) and bias (out,), got {w.shape} and {b.shape}")
        for name, v in (("weights", w), ("bias", b)):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{what} layer {l}: {name} holds a value that is not a finite number")
        out.append({"weights": w.tolist(), "bias": b.tolist()})
    return {"layers": out}


def export_policy(actor, log_std=None, action_space=None, obs_norm=None, critic=None, meta=None, path=None):
    """A policy document from weights trained in Python, checked by the Rust loader (the one the
    CLI and the browser use); written to ``path`` when given.

    ``actor`` (and ``critic``, output size 1): a list of ``(weights (out, in), bias (out,))``
    with tanh between layers. ``action_space``: ``("continuous", n)`` (default, ``n`` = the
    actor's outputs; ``log_std`` of length ``n``, default zeros) or ``("discrete", k)``.
    ``obs_norm``: None or a dict ``mean``, ``var``, ``count`` (``clip`` 10, ``epsilon`` 1e-8).
    ``meta``: provenance (e.g. ``{"at_bound": "hold"}`` for a policy trained with held hinges).
    """
    actor = [(np.asarray(w, dtype=np.float64), np.asarray(b, dtype=np.float64)) for w, b in actor]
    if not actor:
        raise ValueError("the actor needs at least one layer")
    sizes = [actor[0][0].shape[1]] + [w.shape[0] for w, _ in actor]
    kind, size = action_space if action_space is not None else ("continuous", sizes[-1])
    if kind == "continuous":
        log_std = np.zeros(size) if log_std is None else np.asarray(log_std, dtype=np.float64)
        if not np.all(np.isfinite(log_std)):
            raise ValueError("log_std holds a value that is not a finite number")
        log_std = log_std.tolist()
    elif kind == "discrete":
        if log_std is not None and len(log_std) != 0:
            raise ValueError("a discrete policy has no log_std")
        log_std = []
    else:
        raise ValueError(f"action_space kind must be 'continuous' or 'discrete', got {kind!r}")
    norm = None
    if obs_norm is not None:
        norm = {
            "mean": np.asarray(obs_norm["mean"], dtype=np.float64).tolist(),
            "var": np.asarray(obs_norm["var"], dtype=np.float64).tolist(),
            "count": float(obs_norm["count"]),
            "clip": float(obs_norm.get("clip", 10.0)),
            "epsilon": float(obs_norm.get("epsilon", 1e-8)),
        }
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "observation_size": int(sizes[0]),
        "action_space": {kind: int(size)},
        "hidden": [int(h) for h in sizes[1:-1]],
        "activation": "tanh",
        "obs_norm": norm,
        "actor": _net(actor, "actor"),
        "log_std": log_std,
        "critic": None if critic is None else _net(critic, "critic"),
        "meta": dict(meta or {}),
    }
    text = json.dumps(doc)
    _native.RustPolicy(text)
    if path is not None:
        with open(os.fspath(path), "w", encoding="utf-8") as f:
            f.write(text)
    return doc


def to_torch(policy):
    """A PyTorch ``nn.Module`` computing ``policy``'s actor outputs (normaliser included, float64);
    needs torch."""
    import torch
    from torch import nn

    class PolicyModule(nn.Module):
        def __init__(self):
            super().__init__()
            layers = []
            for i, (w, b) in enumerate(policy.actor):
                lin = nn.Linear(w.shape[1], w.shape[0], dtype=torch.float64)
                with torch.no_grad():
                    lin.weight.copy_(torch.from_numpy(w))
                    lin.bias.copy_(torch.from_numpy(b))
                layers.append(lin)
                if i + 1 < len(policy.actor):
                    layers.append(nn.Tanh())
            self.actor = nn.Sequential(*layers)
            n = policy.obs_norm
            mean = np.zeros(policy.observation_size)
            scale = np.ones(policy.observation_size)
            clip = 1e300
            if n is not None:
                clip = float(n.get("clip", 10.0))
                if float(n["count"]) != 0.0:
                    mean = np.asarray(n["mean"], dtype=np.float64)
                    scale = np.sqrt(np.asarray(n["var"], dtype=np.float64) + float(n.get("epsilon", 1e-8)))
            self.register_buffer("obs_mean", torch.from_numpy(mean))
            self.register_buffer("obs_scale", torch.from_numpy(scale))
            self.clip = clip
            self.log_std = nn.Parameter(torch.from_numpy(policy.log_std.copy()))

        def forward(self, obs):
            x = torch.clamp((obs - self.obs_mean) / self.obs_scale, -self.clip, self.clip)
            return self.actor(x)

    return PolicyModule()


def from_torch(module, template):
    """The policy document of a :func:`to_torch` module (weights trained in torch), with the
    action space, normaliser and meta of ``template`` (a :class:`NumpyPolicy`)."""
    linears = [m for m in module.actor if hasattr(m, "weight")]
    actor = [(m.weight.detach().cpu().double().numpy(), m.bias.detach().cpu().double().numpy()) for m in linears]
    continuous = template.action_kind == "continuous"
    return export_policy(
        actor,
        log_std=module.log_std.detach().cpu().double().numpy() if continuous else None,
        action_space=(template.action_kind, template.action_size),
        obs_norm=template.obs_norm,
        critic=template.critic,
        meta=template.meta,
    )
