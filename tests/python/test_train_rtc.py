"""The randomized temporal contrastive loss (METHOD.md pseudocode)."""
import torch
import torch.nn.functional as F

from danceanyway.train.losses import rtc_loss, rtc_partners, segment_starts

torch.set_num_threads(1)
M, D = 25, 5


def _two_vector_clip(b_frames: range) -> torch.Tensor:
    """(1, 70, 22, 3): every frame holds vector a, except b_frames which hold b ⟂ a."""
    u = torch.zeros(1, 70, 22, 3)
    u[..., 0] = 1.0
    for t in b_frames:
        u[:, t] = 0.0
        u[:, t, :, 1] = 1.0
    return u


def test_starts() -> None:
    assert segment_starts(70, M, D).tolist() == [0, 5, 10, 15, 20, 25, 30, 35, 40, 45]


def test_partner_is_the_least_similar_far_segment() -> None:
    starts = segment_starts(70, M, D)
    u = _two_vector_clip(range(35, 60))  # segment 35 is all b: orthogonal to the all-a segment 0
    partner = rtc_partners(u, torch.tensor([0]), starts, M)
    assert starts[partner].item() == 35


def test_partner_must_not_overlap_the_anchor() -> None:
    starts = segment_starts(70, M, D)
    # Anchor 0 is all a. Segment 5 (all b) is the least similar overall but overlaps it;
    # of the far segments, 25 (b on 25–29 only, |cos| = 0.8) beats 30–45 (all a, |cos| = 1).
    u = _two_vector_clip(range(5, 30))
    assert starts[rtc_partners(u, torch.tensor([0]), starts, M)].item() == 25
    torch.manual_seed(0)
    u = torch.randn(64, 70, 22, 3)
    n = torch.randint(len(starts), (64,))
    assert ((starts[rtc_partners(u, n, starts, M)] - starts[n]).abs() >= M).all()


def test_loss_is_on_the_latent_and_n_is_fresh_every_step() -> None:
    torch.manual_seed(0)
    u = torch.randn(16, 70, 22, 3)
    z = torch.randn(16, 70, 8, requires_grad=True)
    draws = []
    for _ in range(4):
        loss, n, partner = rtc_loss(z, u, M, D, None, randomized=True)
        draws.append(n)
        flat = lambda x, s: torch.stack([x[i, s[i]:s[i] + M].reshape(-1) for i in range(16)])
        manual = F.cosine_similarity(flat(z, n), flat(z, partner), dim=-1).abs().mean()
        assert torch.allclose(loss, manual, atol=1e-6)
    assert len(torch.cat(draws).unique()) > 3  # n spreads over the starts…
    assert any(not torch.equal(a, b) for a, b in zip(draws, draws[1:]))  # …and changes between steps
    loss.backward()
    assert z.grad is not None and z.grad.abs().sum() > 0


def test_without_randomization_n_is_zero() -> None:
    torch.manual_seed(0)
    for _ in range(3):
        _, n, partner = rtc_loss(torch.randn(8, 70, 4), torch.randn(8, 70, 22, 3), M, D, None, randomized=False)
        assert n.tolist() == [0] * 8 and (partner >= M).all()
