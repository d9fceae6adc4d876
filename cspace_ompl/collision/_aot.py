"""Ahead-of-time builds of the kernels, kept in the model cache (placeholder)."""

from __future__ import annotations


def load():
    return None
