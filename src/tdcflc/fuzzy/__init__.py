"""tdcflc.fuzzy"""
