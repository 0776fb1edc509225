// The render and trace commands (being split out of main.cpp).
