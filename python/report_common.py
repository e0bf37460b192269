"""What the report scripts share: writing one figure as PNG and PDF."""
import matplotlib.pyplot as plt


def save_figure(fig, out, name, title, written):
    """Titles, lays out and writes fig as OUT/name.png and .pdf; records (name, title)."""
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    for ext in ("png", "pdf"):
        fig.savefig(out / f"{name}.{ext}", dpi=150)
    plt.close(fig)
    written.append((name, title))
