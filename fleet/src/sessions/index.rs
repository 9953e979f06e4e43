//! The redb index of the session store: session id -> [`SessionEntry`].
//! It is derived data: the JSONL files are the truth and the index is
//! rebuilt from them whenever it is missing, broken or behind.

use std::path::Path;

use redb::{Database, ReadableDatabase, ReadableTable, ReadableTableMetadata, TableDefinition};

use hri_shared::durable;

use super::{SessionEntry, StoreError};

const SESSIONS: TableDefinition<&str, &[u8]> = TableDefinition::new("sessions");

pub(super) struct Index {
    db: Database,
}

fn idx(e: impl Into<redb::Error>) -> StoreError {
    StoreError::Index(e.into().to_string())
}

impl Index {
    /// Opens or creates the index. A file redb cannot open is moved aside
    /// (`<name>.broken`) and a new one started, since the files can always
    /// rebuild it.
    pub(super) fn open(path: &Path) -> Result<Self, StoreError> {
        let new = !path.exists();
        let db = match Database::create(path) {
            // A new file's name made durable with it (the index would be
            // rebuilt anyway, but not redone on every crash).
            Ok(db) if new => {
                sync_parent(path)?;
                db
            }
            Ok(db) => db,
            Err(e) => {
                let aside = path.with_extension("redb.broken");
                tracing::warn!(
                    "session index {} cannot be opened ({e}); moved to {} and rebuilt",
                    path.display(),
                    aside.display()
                );
                // Both steps fsynced with their folder: after a crash the
                // next open finds either the broken file (and moves it
                // again) or none (and starts afresh); either way the files
                // rebuild the index.
                durable::rename_durable(path, &aside).map_err(|source| StoreError::Io {
                    path: path.to_owned(),
                    source,
                })?;
                let db = Database::create(path).map_err(idx)?;
                sync_parent(path)?;
                db
            }
        };
        let tx = db.begin_write().map_err(idx)?;
        tx.open_table(SESSIONS).map_err(idx)?;
        tx.commit().map_err(idx)?;
        Ok(Self { db })
    }

    pub(super) fn get(&self, id: &str) -> Result<Option<SessionEntry>, StoreError> {
        let tx = self.db.begin_read().map_err(idx)?;
        let t = tx.open_table(SESSIONS).map_err(idx)?;
        match t.get(id).map_err(idx)? {
            Some(v) => decode(id, v.value()).map(Some),
            None => Ok(None),
        }
    }

    pub(super) fn all(&self) -> Result<Vec<SessionEntry>, StoreError> {
        let tx = self.db.begin_read().map_err(idx)?;
        let t = tx.open_table(SESSIONS).map_err(idx)?;
        let mut out = Vec::new();
        for row in t.iter().map_err(idx)? {
            let (k, v) = row.map_err(idx)?;
            out.push(decode(k.value(), v.value())?);
        }
        Ok(out)
    }

    pub(super) fn len(&self) -> Result<u64, StoreError> {
        let tx = self.db.begin_read().map_err(idx)?;
        let t = tx.open_table(SESSIONS).map_err(idx)?;
        t.len().map_err(idx)
    }

    /// Inserts and removes in one transaction, so the index never holds
    /// half a batch. `durable` makes redb fsync on commit (and so every
    /// earlier commit too); without it a crash may lose the commit, which
    /// the next open's reconcile redoes from the files.
    pub(super) fn apply(
        &self,
        put: &[SessionEntry],
        remove: &[String],
        durable: bool,
    ) -> Result<(), StoreError> {
        if put.is_empty() && remove.is_empty() && !durable {
            return Ok(());
        }
        let mut tx = self.db.begin_write().map_err(idx)?;
        if !durable {
            tx.set_durability(redb::Durability::None).map_err(idx)?;
        }
        {
            let mut t = tx.open_table(SESSIONS).map_err(idx)?;
            for e in put {
                let bytes = serde_json::to_vec(e).map_err(|e| StoreError::Index(e.to_string()))?;
                t.insert(e.session.as_str(), bytes.as_slice())
                    .map_err(idx)?;
            }
            for id in remove {
                t.remove(id.as_str()).map_err(idx)?;
            }
        }
        tx.commit().map_err(idx)
    }
}

fn sync_parent(path: &Path) -> Result<(), StoreError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    durable::sync_dir(dir).map_err(|source| StoreError::Io {
        path: dir.to_owned(),
        source,
    })
}

fn decode(id: &str, bytes: &[u8]) -> Result<SessionEntry, StoreError> {
    serde_json::from_slice(bytes)
        .map_err(|e| StoreError::Index(format!("entry {id:?} cannot be read: {e}")))
}
