"""dmtf.models.attention against the torch modules it replaces: same init, parameters and outputs."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from dmtf.models.attention import Attention, Encoder, EncoderLayer

D, HEADS, FF = 16, 2, 24


def test_attention_initialises_and_computes_as_multihead_attention() -> None:
    torch.manual_seed(3)
    ours = Attention(D, HEADS)
    torch.manual_seed(3)
    ref = nn.MultiheadAttention(D, HEADS, batch_first=True)
    assert ours.state_dict().keys() == ref.state_dict().keys()
    for name, value in ref.state_dict().items():
        torch.testing.assert_close(ours.state_dict()[name], value, rtol=0, atol=0, msg=name)
    x, memory = torch.randn(5, 7, D), torch.randn(5, 11, D)
    torch.testing.assert_close(ours(x)[0], ref(x, x, x, need_weights=False)[0])
    out, weights = ours(x, memory, need_weights=True)
    ref_out, ref_weights = ref(x, memory, memory, need_weights=True, average_attn_weights=False)
    torch.testing.assert_close(out, ref_out)
    torch.testing.assert_close(weights, ref_weights)
    assert weights.shape == (5, HEADS, 7, 11)
    torch.testing.assert_close(weights.sum(-1), torch.ones(5, HEADS, 7))


@pytest.mark.parametrize("training", [False, True])
def test_encoder_matches_transformer_encoder(training: bool) -> None:
    torch.manual_seed(4)
    ours = Encoder(EncoderLayer(D, HEADS, FF), 2)
    torch.manual_seed(4)
    layer = nn.TransformerEncoderLayer(D, HEADS, FF, 0.0, batch_first=True)
    ref = nn.TransformerEncoder(layer, 2, enable_nested_tensor=False)
    assert ours.state_dict().keys() == ref.state_dict().keys()
    for name, value in ref.state_dict().items():
        torch.testing.assert_close(ours.state_dict()[name], value, rtol=0, atol=0, msg=name)
    ours.train(training), ref.train(training)
    x = torch.randn(4, 9, D, requires_grad=True)
    out, ref_out = ours(x), ref(x)
    torch.testing.assert_close(out, ref_out)
    if training:  # the gradients agree too
        (grad,) = torch.autograd.grad(out.square().sum(), x)
        (ref_grad,) = torch.autograd.grad(ref_out.square().sum(), x)
        torch.testing.assert_close(grad, ref_grad)


def test_attention_dropout_is_off_in_eval_and_on_in_training() -> None:
    attn = Attention(D, HEADS, dropout=0.5)
    x = torch.randn(3, 6, D)
    attn.eval()
    torch.testing.assert_close(attn(x)[0], attn(x)[0])
    attn.train()
    assert not torch.equal(attn(x)[0], attn(x)[0])


def test_heads_must_divide_the_width() -> None:
    with pytest.raises(ValueError, match="d_model 10 is not divisible by num_heads 3"):
        Attention(10, 3)
