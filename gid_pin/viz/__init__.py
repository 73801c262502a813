"""What a user looks at: plots, the meshcat scene and HTML export, the live viewer."""
