human ako object;
human ako object;
