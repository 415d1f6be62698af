"""Real tiles: exact real sizes from a finite stock, and numbered placement sheets for laying them."""
