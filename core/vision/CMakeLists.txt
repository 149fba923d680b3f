# seekmap_vision: object teaching, RFCH detection, zoom planning and SIFT
# verification (seed sections 4.1-4.3). Pure library: no files, no threads.
